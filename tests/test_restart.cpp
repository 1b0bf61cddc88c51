// A run of 2N steps equals N steps + restart + N steps, byte for byte on the fields.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <sstream>

#include "common/error.hpp"
#include "io/hdf5_file.hpp"
#include "support.hpp"
#include "tank_support.hpp"

using namespace demvof;

namespace {
void run(const std::string& text, const std::string& dir, const std::vector<std::string>& ov,
         const std::string& restart = "") {
  auto sim = make_simulation(test::parse(text, ov), dir);
  sim->start(restart);
  const RunResult r = sim->run();
  ASSERT_EQ(r.status, RunStatus::completed) << r.message;
}

std::vector<double> field(const std::string& file, const std::string& name) {
  return h5::File::open_read(file).read(name);
}
}  // namespace

TEST(Restart, ContinuesBitForBit) {
  // 0.1 s output interval so that outputs fall on both sides of the restart point.
  const std::string text = test::sphere_case(20, 3.0);
  const std::vector<std::string> common{"output.interval=0.1"};
  const std::string a = test::scratch_dir("restart-a"), b = test::scratch_dir("restart-b");
  auto with = [&](std::vector<std::string> extra) {
    extra.insert(extra.begin(), common.begin(), common.end());
    return extra;
  };
  run(text, a, with({"time.max_steps=60"}));
  run(text, b, with({"time.max_steps=30"}));
  run(text, b, with({"time.max_steps=30"}), b + "/checkpoint.h5");

  const auto fa = field(a + "/checkpoint.h5", "/fields/alpha");
  const auto fb = field(b + "/checkpoint.h5", "/fields/alpha");
  ASSERT_EQ(fa.size(), fb.size());
  EXPECT_EQ(0, std::memcmp(fa.data(), fb.data(), fa.size() * sizeof(double))) << "alpha differs after restart";
  EXPECT_EQ(h5::File::open_read(a + "/checkpoint.h5").attr_double("/", "time"),
            h5::File::open_read(b + "/checkpoint.h5").attr_double("/", "time"));

  // every field output file, before and after the restart point, is the same file
  int compared = 0;
  for (const auto& e : std::filesystem::directory_iterator(a + "/fields")) {
    const std::string other = b + "/fields/" + e.path().filename().string();
    ASSERT_TRUE(std::filesystem::exists(other)) << other;
    EXPECT_EQ(test::read_file(e.path().string()), test::read_file(other)) << e.path();
    ++compared;
  }
  EXPECT_GE(compared, 3);
  EXPECT_EQ(test::read_file(a + "/fields.xdmf"), test::read_file(b + "/fields.xdmf"));

  // the time series continues where it stopped: same rows, same times and steps
  const std::string ta = test::read_file(a + "/timeseries.csv"), tb = test::read_file(b + "/timeseries.csv");
  EXPECT_EQ(std::count(ta.begin(), ta.end(), '\n'), std::count(tb.begin(), tb.end(), '\n'));
}

TEST(Restart, ATurningImpellerWithTurbulenceContinuesBitForBit) {
  // the paper's flat unbaffled tank at 10 mm, RSM and k-epsilon with wall functions on
  // the turning blades (their wall cells come from the impeller's forced faces each
  // step); the eddy viscosity the next step's wall functions use, and what the fluid
  // reads of the model, come from the checkpoint, not recomputed from it
  const std::string src = std::string(DEMVOF_SOURCE_DIR) + "/cases/stirred-tank/flat-unbaffled.toml";
  for (const std::string model : {"rsm", "k_epsilon"}) {
    const auto go = [&](const std::string& dir, int steps, const std::string& restart) {
      RunResult r;
      test::run_tank_case(src,
                          {"domain.cells=[20,20,26]", "time.max_steps=" + std::to_string(steps),
                           "turbulence.model=\"" + model + "\"", "particles.model=\"none\"", "coupling.model=\"none\""},
                          dir, r, restart);
      ASSERT_EQ(r.status, RunStatus::completed) << r.message;
    };
    const std::string a = test::scratch_dir("restart-tank-a-" + model), b = test::scratch_dir("restart-tank-b-" + model);
    go(a, 16, "");
    go(b, 8, "");
    go(b, 8, b + "/checkpoint.h5");
    for (const char* name : {"/fields/u_x", "/fields/u_z", "/fields/alpha", "/fields/pressure", "/fields/turbulent_dissipation", "/fields/turbulent_viscosity"}) {
      const auto fa = field(a + "/checkpoint.h5", name), fb = field(b + "/checkpoint.h5", name);
      ASSERT_EQ(fa.size(), fb.size()) << name;
      EXPECT_EQ(0, std::memcmp(fa.data(), fb.data(), fa.size() * sizeof(double))) << model << ": " << name << " differs after restart";
    }
  }
}

TEST(Restart, RefusesACheckpointOfAnotherGrid) {
  const std::string dir = test::scratch_dir("restart-grid");
  run(test::sphere_case(16, 0.5), dir, {"time.max_steps=2"});
  auto sim = make_simulation(test::parse(test::sphere_case(20, 0.5)), dir);
  try {
    sim->start(dir + "/checkpoint.h5");
    FAIL() << "a 16^3 checkpoint was accepted for a 20^3 case";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("key 'domain.cells': checkpoint grid 16x16x16 does not match the case's 20x20x20"),
              std::string::npos)
        << e.what();
  }
}

TEST(Restart, RefusesAFileThatIsNotACheckpoint) {
  const std::string dir = test::scratch_dir("restart-bad");
  test::write_file(dir + "/junk.h5", "not hdf5");
  auto sim = make_simulation(test::parse(test::sphere_case(8, 0.5)), dir);
  EXPECT_THROW(sim->start(dir + "/junk.h5"), InputError);
  auto sim2 = make_simulation(test::parse(test::sphere_case(8, 0.5)), dir);
  EXPECT_THROW(sim2->start(dir + "/missing.h5"), InputError);
}

// The demo tank (two-way coupling, the impeller closed to the projection, its torque a
// running mean, the particles' held pressure) with 500 spheres and `extra` keys: 2N steps
// against N + restart + N, the fields and the time series' last row the same to the bit.
// Returns the cells a blade held at the checkpoint.
static double expect_coupled_restart_bit_for_bit(const std::vector<std::string>& extra, const std::string& tag) {
  const std::string src = std::string(DEMVOF_SOURCE_DIR) + "/cases/demo.toml";
  const auto go = [&](const std::string& dir, int steps, const std::string& restart) {
    RunResult r;
    std::vector<std::string> keys{"insertion.count=500", "time.max_steps=" + std::to_string(steps)};
    keys.insert(keys.end(), extra.begin(), extra.end());
    test::run_tank_case(src, keys, dir, r, restart);
    EXPECT_EQ(r.status, RunStatus::completed) << r.message;
  };
  const std::string a = test::scratch_dir("restart-coupled-a" + tag), b = test::scratch_dir("restart-coupled-b" + tag);
  go(a, 24, "");
  go(b, 12, "");
  const auto held_at = [](const std::string& csv) {  // the last row's held cells, if any
    std::stringstream in(test::read_file(csv));
    std::string header, line, last;
    std::getline(in, header);
    while (std::getline(in, line))
      if (!line.empty()) last = line;
    std::stringstream hs(header), ls(last);
    for (std::string h, v; std::getline(hs, h, ',') && std::getline(ls, v, ',');)
      if (h == "blade_held_porosity_cells") return std::stod(v);
    return 0.0;
  };
  const double held = held_at(b + "/timeseries.csv");
  go(b, 12, b + "/checkpoint.h5");
  for (const char* name : {"/fields/u_x", "/fields/alpha", "/fields/pressure", "/fields/porosity", "/fields/coupling_particle_pressure"}) {
    const auto fa = field(a + "/checkpoint.h5", name), fb = field(b + "/checkpoint.h5", name);
    EXPECT_EQ(fa.size(), fb.size()) << name;
    if (fa.size() != fb.size()) continue;
    EXPECT_EQ(0, std::memcmp(fa.data(), fb.data(), fa.size() * sizeof(double))) << name << " differs after restart";
  }
  // the time series' last row, column by column (torque, power number, ...), but for the
  // wall time the voxelisation took
  const auto cells = [](const std::string& line) {
    std::vector<std::string> out;
    std::stringstream s(line);
    for (std::string c; std::getline(s, c, ',');) out.push_back(c);
    return out;
  };
  const auto rows = [&](const std::string& csv) {
    std::stringstream in(test::read_file(csv));
    std::string header, line, last;
    std::getline(in, header);
    while (std::getline(in, line))
      if (!line.empty()) last = line;
    return std::make_pair(cells(header), cells(last));
  };
  const auto [names, ra] = rows(a + "/timeseries.csv");
  const auto rb = rows(b + "/timeseries.csv").second;
  EXPECT_EQ(ra.size(), rb.size());
  if (ra.size() != rb.size()) return held;
  for (std::size_t c = 0; c < ra.size(); ++c)
    if (names[c] != "voxelise_seconds") {
      EXPECT_EQ(ra[c], rb[c]) << names[c] << " differs after restart";
    }
  return held;
}

TEST(Restart, ACoupledTankWithItsTurningImpellerContinuesBitForBit) {
  expect_coupled_restart_bit_for_bit({}, "");
}

TEST(Restart, SpheresAmongTheBladesContinueBitForBit) {
  // spheres poured about the blades, so that at the checkpoint the blades seal cells
  // whose porosity the flow holds (not the particles' of that moment)
  const double held = expect_coupled_restart_bit_for_bit(
      {"insertion.region_lower=[-0.05, -0.05, 0.055]", "insertion.region_upper=[0.05, 0.05, 0.075]"}, "-blades");
  EXPECT_GT(held, 0.0);
}
