// A step far shorter than the usual one (to land on an output, checkpoint or schedule
// time) must change nothing in a coupled run: every term of the step has to scale with
// it. In the stirred tank with its bed, a step of a thousandth of the usual one once
// drove the fluid beside the blades to 2.5 times the tip speed and the impeller's power
// number to 900 (the blades' leak through the projection, re-imposed each step; the
// porosity kernel's jumps divided by the step; the forcing's impulse over the step).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "support.hpp"
#include "tank_support.hpp"

using namespace demvof;

namespace {

using Rows = std::vector<std::map<std::string, double>>;

Rows read_timeseries(const std::string& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  for (std::stringstream s(line); std::getline(s, line, ',');) names.push_back(line);
  Rows rows;
  while (std::getline(in, line)) {
    std::map<std::string, double> row;
    std::stringstream s(line);
    for (std::size_t c = 0; c < names.size() && std::getline(s, line, ','); ++c) row[names[c]] = std::stod(line);
    rows.push_back(std::move(row));
  }
  return rows;
}

double largest(const Rows& rows, const std::string& column, double from) {
  double m = 0.0;
  for (const auto& r : rows)
    if (r.at("time") > from) m = std::max(m, r.at(column));
  return m;
}

void run_tank(const std::string& dir, const std::vector<std::string>& overrides, const std::string& restart = "") {
  RunResult r;
  test::run_tank_case("cases/demo.toml", overrides, dir, r, restart);
  ASSERT_EQ(r.status, RunStatus::completed) << r.message;
}

}  // namespace

TEST(LandingStep, AThousandthOfTheStepInAStirredBedChangesNothing) {
  // The demo's tank (6.25 mm cells, the impeller at 400 rpm) with 6000 of the paper's
  // spheres dropped onto its head: 0.2 s to settle into a bed that the impeller's flow
  // works on, then 0.03 s more, once as usual and once with a schedule time 1 us after
  // the start, which the run must land on (about 1/1000 of its step).
  const double t0 = 0.2, t1 = 0.23;
  const std::vector<std::string> bed{"insertion.count=6000", "insertion.region_upper=[0.07, 0.07, 0.03]"};
  auto with = [&](std::vector<std::string> extra) {
    extra.insert(extra.begin(), bed.begin(), bed.end());
    return extra;
  };
  const std::string settle = test::scratch_dir("settle"), usual = test::scratch_dir("usual"),
                    landing = test::scratch_dir("landing");
  run_tank(settle, with({"time.end=" + std::to_string(t0), "output.interval=" + std::to_string(t0)}));
  const std::string checkpoint = settle + "/checkpoint.h5";
  const std::vector<std::string> more{"time.end=" + std::to_string(t1), "output.interval=0.01"};
  run_tank(usual, with(more), checkpoint);
  auto landed = with(more);
  landed.push_back("schedule.changes=[\"" + std::to_string(t0 + 1e-6) + " fluid.gas_density = 1.0\"]");
  run_tank(landing, landed, checkpoint);

  const Rows a = read_timeseries(usual + "/timeseries.csv"), b = read_timeseries(landing + "/timeseries.csv");
  double shortest = 1.0;
  for (const auto& r : b)
    if (r.at("time") > t0) shortest = std::min(shortest, r.at("dt"));
  const double usual_dt = a.back().at("dt");
  ASSERT_LT(shortest, 2e-3 * usual_dt) << "the run did not take the short step";

  // The tip speed bounds the fluid's speed in both; the bed's overlaps and the particles'
  // kinetic energy stay what the usual run has (their own variation over 0.03 s is some
  // 10-30 %; the broken step gave 2.5x the speed and 1.8x the kinetic energy).
  const double tip = 400.0 / 60.0 * 2.0 * 3.14159265358979 * 0.0475;
  for (const char* c : {"max_velocity", "max_overlap", "particles_kinetic_energy", "power_number"})
    std::printf("%-26s usual %.4g  with the short step %.4g\n", c, largest(a, c, t0), largest(b, c, t0));
  EXPECT_LE(largest(b, "max_velocity", t0), 1.25 * tip);
  EXPECT_LE(largest(b, "max_velocity", t0), 1.1 * largest(a, "max_velocity", t0));
  EXPECT_LE(largest(b, "max_overlap", t0), 1.2 * largest(a, "max_overlap", t0));
  EXPECT_LE(largest(b, "particles_kinetic_energy", t0), 1.2 * largest(a, "particles_kinetic_energy", t0));
  // the impeller's power number: the step's impulse is not read as a torque over the step
  EXPECT_LE(largest(b, "power_number", t0), 1.2 * largest(a, "power_number", t0));
  EXPECT_LT(largest(b, "max_overlap", t0), 0.1);
}
