// DEM through the case file: insertion, walls from the domain, bad input, particle
// output, and restart that continues bit for bit with the contact history.
#include <gtest/gtest.h>

#include <cstring>
#include <set>

#include "common/error.hpp"
#include "dem/dem_module.hpp"
#include "io/hdf5_file.hpp"
#include "support.hpp"

using namespace demvof;

namespace {
std::string dem_case(int n = 6, double end = 0.02) {
  std::ostringstream s;
  s << "[domain]\nsize = [0.02, 0.02, 0.04]\ncells = [4, 4, 8]\n[time]\nend = " << end
    << "\n[flow]\nmodel = \"none\"\n[particles]\nmodel = \"dem\"\ndiameter = 0.002\nrolling_friction = 0.02\n"
    << "[insertion]\nmode = \"random\"\ncount = " << n * n * n << "\nseed = 7\nregion_upper = [0.02, 0.02, 0.03]\n"
    << "[output]\ninterval = 0.01\nprogress_interval = 1000.0\ntimeseries_every = 100\n";
  return s.str();
}

std::string error_of(const std::string& text, const std::vector<std::string>& ov = {}) {
  try {
    auto sim = make_simulation(test::parse(text, ov), test::scratch_dir("err"));
    sim->start();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}
}  // namespace

TEST(DemModule, LatticeInsertionWithIdsAndHeightBands) {
  auto sim = make_simulation(test::parse(dem_case(), {"insertion.mode=lattice", "insertion.lattice_count=[5,5,6]"}),
                             test::scratch_dir("lattice"));
  sim->start();
  const ParticleView p = sim->state().particles();
  ASSERT_EQ(p.count, 150u);
  std::set<double> ids(p.scalars.at("id").begin(), p.scalars.at("id").end());
  EXPECT_EQ(ids.size(), 150u);
  int per_band[3] = {0, 0, 0};
  for (double b : p.scalars.at("band")) ++per_band[static_cast<int>(b)];
  EXPECT_EQ(per_band[0], 50);  // 6 layers: two per band
  EXPECT_EQ(per_band[1], 50);
  EXPECT_EQ(per_band[2], 50);
  EXPECT_DOUBLE_EQ(p.position[2], 0.001);  // first centre one radius above the floor
}

TEST(DemModule, BadParticleInputIsRefusedWithFileLineKey) {
  EXPECT_NE(error_of(dem_case(), {"particles.diameter=0.05"}).find("key 'particles.diameter': particles of diameter 0.05 m do not fit in the domain"),
            std::string::npos);
  EXPECT_NE(error_of(dem_case(), {"insertion.mode=lattice", "insertion.lattice_count=[20,20,20]"}).find("key 'insertion.lattice_count': the lattice does not fit"),
            std::string::npos);
  EXPECT_NE(error_of(dem_case(), {"boundary.x=periodic", "particles.diameter=0.009", "insertion.count=2"})
                .find("key 'boundary.x': a periodic side for particles needs the domain at least 0.0225 m long along x"),
            std::string::npos);
  EXPECT_NE(error_of(dem_case(), {"insertion.count=100000"}).find("key 'insertion.count': only"), std::string::npos);
  EXPECT_NE(error_of(dem_case(), {"particles.dt_fraction=0.5"}).find("key 'particles.dt_fraction': value 0.5 is out of range"),
            std::string::npos);
}

TEST(DemModule, PeriodicSidesLetTheParticlesThroughAndKeepThemInTheDomain) {
  // gravity tilted along x, x periodic: the spheres slide and roll through the x sides
  // for ever; none is lost, every centre stays in the domain, and none stops at a wall
  auto sim = make_simulation(test::parse(dem_case(5, 0.15), {"boundary.x=periodic", "physics.gravity=[4.0, 0.0, -9.81]",
                                                             "particles.rolling_friction=0.0"}),
                             test::scratch_dir("periodic"));
  sim->start();
  ASSERT_EQ(sim->run().status, RunStatus::completed);
  const ParticleView p = sim->state().particles();
  ASSERT_EQ(p.count, 125u);
  double vx = 0.0;
  for (std::size_t i = 0; i < p.count; ++i) {
    EXPECT_GE(p.position[3 * i], 0.0);
    EXPECT_LT(p.position[3 * i], 0.02);
    vx += p.vectors.at("velocity")[3 * i] / static_cast<double>(p.count);
  }
  // a wall would hold them at rest; free, they gain about g_x t (less the rolling share)
  EXPECT_GT(vx, 0.2);
}

TEST(DemModule, TwoParticleTypesAreInsertedInTheirSharesWithTheirOwnSizeAndDensity) {
  auto sim = make_simulation(
      test::parse(dem_case(6), {"particles.types=2", "particles.type_share=[1.0, 3.0]",
                                "particles.type_diameter=[0.002, 0.0015]", "particles.type_density=[2500.0, 7800.0]",
                                "particles.pair_restitution=[0.5, 0.6, 0.7]"}),
      test::scratch_dir("types"));
  sim->start();
  const ParticleView p = sim->state().particles();
  ASSERT_EQ(p.count, 216u);
  int count[2] = {0, 0};
  for (std::size_t i = 0; i < p.count; ++i) {
    const int t = static_cast<int>(p.scalars.at("type")[i]);
    ++count[t];
    EXPECT_DOUBLE_EQ(p.scalars.at("diameter")[i], t == 0 ? 0.002 : 0.0015);
  }
  EXPECT_EQ(count[0], 54);   // a quarter
  EXPECT_EQ(count[1], 162);  // three quarters
  EXPECT_NE(error_of(dem_case(), {"particles.types=2", "particles.type_density=[2500.0]"})
                .find("key 'particles.type_density': needs one value per particle type (particles.types = 2), got 1"),
            std::string::npos);
  EXPECT_NE(error_of(dem_case(), {"particles.types=2", "particles.pair_friction=[0.5, 0.5]"})
                .find("key 'particles.pair_friction': needs one value per pair of types, the upper triangle: 3"),
            std::string::npos);
}

TEST(DemModule, ParticlesFallSettleAndAreWritten) {
  const std::string dir = test::scratch_dir("settle");
  auto sim = make_simulation(test::parse(dem_case(6, 0.3), {"output.interval=0.15"}), dir);
  sim->start();
  ASSERT_EQ(sim->run().status, RunStatus::completed);
  const auto d = sim->compute_diagnostics();
  auto get = [&](const std::string& k) {
    for (const auto& [n, v] : d)
      if (n == k) return v;
    return -1.0;
  };
  EXPECT_EQ(get("particle_count"), 216.0);
  EXPECT_GT(get("contacts_per_particle"), 3.0);  // a bed, not a dilute cloud
  EXPECT_LT(get("max_overlap"), 0.01);           // Hertz overlaps of a resting bed stay small
  const h5::File f = h5::File::open_read(dir + "/particles/particles_000002.h5");
  EXPECT_EQ(f.dims("/position"), (std::vector<hsize_t>{216, 3}));
  for (const char* a : {"/velocity", "/angular_velocity", "/diameter", "/id", "/band", "/contacts"}) EXPECT_TRUE(f.exists(a)) << a;
  EXPECT_TRUE(std::filesystem::exists(dir + "/particles.xdmf"));
}

TEST(DemModule, RestartContinuesBitForBitWithContactHistory) {
  const std::string a = test::scratch_dir("dem-a"), b = test::scratch_dir("dem-b");
  auto run = [](const std::string& dir, long steps, const std::string& restart = "") {
    auto sim = make_simulation(test::parse(dem_case(6, 1.0), {"time.max_steps=" + std::to_string(steps), "output.interval=0.005"}), dir);
    sim->start(restart);
    ASSERT_EQ(sim->run().status, RunStatus::completed);
  };
  // 3000 steps: the spheres have landed and touch, so tangential and rolling histories matter
  run(a, 3000);
  run(b, 1500);
  run(b, 1500, b + "/checkpoint.h5");
  const auto ea = h5::File::open_read(a + "/checkpoint.h5").read("/modules/dem/engine");
  const auto eb = h5::File::open_read(b + "/checkpoint.h5").read("/modules/dem/engine");
  ASSERT_EQ(ea.size(), eb.size());
  EXPECT_EQ(0, std::memcmp(ea.data(), eb.data(), ea.size() * sizeof(double)));
  for (const auto& e : std::filesystem::directory_iterator(a + "/particles"))
    EXPECT_EQ(test::read_file(e.path().string()), test::read_file(b + "/particles/" + e.path().filename().string()))
        << e.path();
}

namespace {
class PoisonParticle : public Module {
 public:
  explicit PoisonParticle(DemModule* d) : dem_(d) {}
  std::string name() const override { return "poison"; }
  std::string description() const override { return "test"; }
  void setup(State&) override {}
  void initialize(State&) override {}
  void advance(State& st, double) override {
    if (st.step == 4) dem_->engine().particles().f[5] = std::numeric_limits<double>::quiet_NaN();
  }
  DemModule* dem_;
};
}  // namespace

TEST(DemModule, NonFiniteParticleStopsTheRunWithItsId) {
  const std::string dir = test::scratch_dir("dem-nan");
  auto sim = make_simulation(test::parse(dem_case()), dir);
  auto* dem = dynamic_cast<DemModule*>(sim->modules().back().get());
  ASSERT_NE(dem, nullptr);
  // the poison acts before the DEM step (modules run in order): put it first
  sim->add_module(std::make_unique<PoisonParticle>(dem));
  sim->start();
  const RunResult r = sim->run();
  EXPECT_EQ(r.status, RunStatus::numerical_failure);
  EXPECT_NE(r.message.find("non-finite position or velocity of particle id"), std::string::npos) << r.message;
}

TEST(DemModule, RainInsertsAtTheRateAndRestartsMidRainBitForBit) {
  const std::string text = dem_case();
  const std::vector<std::string> rain{"insertion.mode=rain", "insertion.count=300", "insertion.rain_rate=3000",
                                      "insertion.rain_velocity=0.5", "output.interval=0.005"};
  auto with = [&](std::vector<std::string> extra) {
    extra.insert(extra.begin(), rain.begin(), rain.end());
    return extra;
  };
  const std::string a = test::scratch_dir("rain-a"), b = test::scratch_dir("rain-b");
  {
    auto sim = make_simulation(test::parse(text, with({"time.end=0.06"})), a);
    sim->start();
    ASSERT_EQ(sim->run().status, RunStatus::completed);
    const ParticleView p = sim->state().particles();
    // 3000 per second for 0.06 s: 180 in so far, all distinct, none overlapping by more
    // than a Hertz contact does
    EXPECT_EQ(p.count, 180u);
    std::set<double> ids(p.scalars.at("id").begin(), p.scalars.at("id").end());
    EXPECT_EQ(ids.size(), 180u);
    const auto d = sim->compute_diagnostics();
    for (const auto& [k, v] : d)
      if (k == "max_overlap") {
        EXPECT_LT(v, 0.02);
      }
  }
  {
    auto sim = make_simulation(test::parse(text, with({"time.end=0.06", "time.max_steps=3000"})), b);
    sim->start();
    ASSERT_EQ(sim->run().status, RunStatus::completed);
    EXPECT_LT(sim->state().time, 0.06);  // stopped in the middle of the rain
  }
  {
    auto sim = make_simulation(test::parse(text, with({"time.end=0.06"})), b);
    sim->start(b + "/checkpoint.h5");
    ASSERT_EQ(sim->run().status, RunStatus::completed);
  }
  EXPECT_EQ(h5::File::open_read(a + "/checkpoint.h5").read("/modules/dem/engine"),
            h5::File::open_read(b + "/checkpoint.h5").read("/modules/dem/engine"));
}

TEST(DemModule, StartsAtRestAtThePositionsOfAParticlesFile) {
  // insertion.mode = "file": the /position of a particles output (here written by hand)
  const std::string dir = test::scratch_dir("bed");
  const std::vector<double> x{0.005, 0.005, 0.001, 0.015, 0.005, 0.001, 0.010, 0.012, 0.003};
  h5::File::create(dir + "/bed.h5").write("/position", {3, 3}, x.data());
  const std::vector<std::string> file{"insertion.mode=\"file\"", "insertion.file=\"" + dir + "/bed.h5\""};
  auto sim = make_simulation(test::parse(dem_case(), file), dir);
  sim->start();
  const ParticleView v = sim->state().particles();
  ASSERT_EQ(v.count, 3u);
  for (std::size_t c = 0; c < x.size(); ++c) EXPECT_EQ(v.position[c], x[c]);
  for (double u : v.vectors.at("velocity")) EXPECT_EQ(u, 0.0);

  // a missing file, a file without /position and a position outside the domain are input
  // errors at the key
  const std::string missing = error_of(dem_case(), {"insertion.mode=\"file\"", "insertion.file=\"" + dir + "/none.h5\""});
  EXPECT_NE(missing.find("key 'insertion.file': no such file"), std::string::npos) << missing;
  EXPECT_NE(missing.find("--pour"), std::string::npos) << missing;
  h5::File::create(dir + "/other.h5").write("/radius", std::vector<double>{0.001});
  const std::string other = error_of(dem_case(), {"insertion.mode=\"file\"", "insertion.file=\"" + dir + "/other.h5\""});
  EXPECT_NE(other.find("is not a particles file"), std::string::npos) << other;
  const std::vector<double> far{0.005, 0.005, 0.5};
  h5::File::create(dir + "/far.h5").write("/position", {1, 3}, far.data());
  const std::string outside = error_of(dem_case(), {"insertion.mode=\"file\"", "insertion.file=\"" + dir + "/far.h5\""});
  EXPECT_NE(outside.find("lies outside the domain"), std::string::npos) << outside;
  EXPECT_NE(error_of(dem_case(), {"insertion.mode=\"file\""}).find("file needs insertion.file"), std::string::npos);
}
