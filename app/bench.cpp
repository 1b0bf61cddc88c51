// `demvof bench NAME`: throughput of named workloads, measured here and reported as
// rates (never as pass/fail). Google Benchmark micro-benchmarks live in benchmarks/.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>
#include <nlohmann/json.hpp>

#include "case/case_loader.hpp"
#include "commands.hpp"
#include "dem/dem_engine.hpp"
#include "dem/dem_module.hpp"
#include "dem/insertion.hpp"
#include "common/build_info.hpp"
#include "fluid/pressure_solver.hpp"
#include "geometry/geometry_modules.hpp"
#include "geometry/rotating_impeller.hpp"
#include "geometry/tank_builder.hpp"
#include "geometry/tank_geometry_module.hpp"
#include "fluid/two_phase_flow.hpp"
#include "solver/case_setup.hpp"

namespace demvof::app {

namespace {
// VOF transport of a sphere in LeVeque's deformation field, a full solver step
// (flow update, three PLIC sweeps, NaN check) at n^3 cells.
nlohmann::json bench_vof(int n, int steps) {
  char text[512];
  std::snprintf(text, sizeof text,
                "[domain]\nsize=[1,1,1]\ncells=[%d,%d,%d]\n[time]\nend=3.0\n[flow]\nprescribed=\"deformation\"\n"
                "period=3.0\n[interface]\nshape=\"sphere\"\ncenter=[0.35,0.35,0.35]\nradius=0.15\n",
                n, n, n);
  const CaseParameters p = load_case_text(case_schema(), text, "bench-vof");
  // The initial output goes to a scratch folder; the timed loop calls the modules only.
  const std::string scratch = (std::filesystem::temp_directory_path() / "demvof-bench").string();
  auto sim = make_simulation(p, scratch);
  Simulation& s = *sim;
  s.start();
  s.advance_one_step();  // warm-up
  const auto t0 = Clock::now();
  for (int i = 0; i < steps; ++i) s.advance_one_step();
  const double wall = seconds_since(t0);
  const double cells = static_cast<double>(s.state().grid.cell_count());
  nlohmann::json j;
  j["name"] = "vof-deformation-" + std::to_string(n);
  j["cells"] = cells;
  j["steps"] = steps;
  j["wall_s"] = wall;
  j["cell_steps_per_s"] = cells * steps / wall;
  nlohmann::json share = nlohmann::json::object();
  for (const auto& [name, e] : s.timers().entries()) share[name] = e.seconds;
  j["module_seconds"] = share;
  return j;
}
// The LIGGGHTS peer's workload (benchmarks/peers/liggghts-dem.sh): N spheres, d = 2 mm,
// rho = 1200, E = 1e6 Pa, nu = 0.25, e = 0.5, mu = 0.5, mu_r = 0.01 (CDT), box
// 0.19 x 0.19 x 0.25 m with six walls of the same material, gravity -z.
// (a) dilute: random fill at solid fraction 0.04 in z < 0.149 m, 2000 timed steps at 5e-6 s;
// (b) bed: settled at 2e-5 s until v_rms < 5 mm/s (untimed), then 2000 timed steps at 5e-6 s.
nlohmann::json bench_dem(long n, int steps, bool bed, const std::string& bed_state) {
  dem::EngineSettings s;
  s.particle = {1200.0, 1e6, 0.25};
  s.wall = s.particle;
  s.particle_particle = {0.5, 0.5, 0.01};
  s.particle_wall = s.particle_particle;
  s.rolling_model = dem::RollingModel::cdt;
  s.skin = 0.0005;  // d/4, as the peer's 'neighbor 0.0005 bin'
  dem::Engine eng(s);
  dem::add_box_walls(eng, Vec3::Zero(), Vec3(0.19, 0.19, 0.25));
  dem::RandomFillSpec fill;
  fill.radius = 0.001;
  fill.lower = Vec3::Constant(0.001);
  fill.upper = Vec3(0.189, 0.189, 0.148);
  fill.count = n;
  fill.seed = 1;
  const auto x = dem::random_fill_positions(fill);
  const auto band = dem::height_bands(x);
  for (std::size_t i = 0; i < x.size(); ++i) eng.add(x[i], 0.001, static_cast<double>(i), band[i]);
  eng.prepare(5e-6);
  long settle_steps = 0;
  bool bed_reused = false;
  if (bed && !bed_state.empty() && std::filesystem::exists(bed_state)) {
    // the same settled bed as last time (settling takes minutes; the timed steps are
    // the same): the engine's checkpoint of it, written below
    std::ifstream in(bed_state, std::ios::binary);
    std::vector<double> d(static_cast<std::size_t>(std::filesystem::file_size(bed_state)) / sizeof(double));
    in.read(reinterpret_cast<char*>(d.data()), static_cast<std::streamsize>(d.size() * sizeof(double)));
    if (!in || d.empty() || d[0] != static_cast<double>(n))
      throw std::runtime_error("bench dem: " + bed_state + " is not a settled bed of " + std::to_string(n) + " spheres");
    eng.deserialize(d);
    bed_reused = true;
  } else if (bed) {
    for (int chunk = 0; chunk < 60 && (chunk < 5 || eng.rms_speed() > 0.005); ++chunk)
      eng.run(2000, 2e-5), settle_steps += 2000;
    if (!bed_state.empty()) {
      const auto d = eng.serialize();
      std::ofstream out(bed_state, std::ios::binary);
      out.write(reinterpret_cast<const char*>(d.data()), static_cast<std::streamsize>(d.size() * sizeof(double)));
      if (!out) throw std::runtime_error("bench dem: cannot write " + bed_state);
    }
  }
  const long builds_before = eng.neighbor_builds(), near_before = eng.near_list_builds();
  const long in_loop_before = eng.drifts_in_force_loop(), fused_before = eng.fused_half_kicks();
  const double cpu0 = process_cpu_seconds();
  const auto t0 = Clock::now();
  eng.run(steps, 5e-6);  // (as many step() calls, the same bits)
  const double wall = seconds_since(t0);
  const double cpu = process_cpu_seconds() - cpu0;
  nlohmann::json j;
  j["name"] = bed ? "bed" : "dilute";
  j["particles"] = static_cast<double>(eng.particles().size());
  j["steps"] = steps;
  j["wall_s"] = wall;
  j["particle_steps_per_s"] = static_cast<double>(eng.particles().size()) * steps / wall;
  // CPU time of all threads over the timed steps: two builds run at once on one core
  // (taskset) share its state of the moment, so their ratio of CPU times is an A/B
  // comparison that a noisy shared machine does not spoil
  j["cpu_s"] = cpu;
  j["contacts_per_particle"] = 2.0 * static_cast<double>(eng.stats().contacts) / static_cast<double>(eng.particles().size());
  j["neighbor_builds"] = eng.neighbor_builds() - builds_before;  // in the timed steps
  j["near_list_builds"] = eng.near_list_builds() - near_before;
  j["drifts_in_force_loop"] = eng.drifts_in_force_loop() - in_loop_before;
  j["fused_half_kicks"] = eng.fused_half_kicks() - fused_before;
  // the pairs the force loop tests each step (the near lists: listed pairs within a
  // quarter of the skin of contact)
  j["near_pairs_per_particle"] = static_cast<double>(eng.near_pairs()) / static_cast<double>(eng.particles().size());
  j["listed_pairs_per_particle"] = static_cast<double>(eng.neighbor_pairs()) / static_cast<double>(eng.particles().size());
  j["wall_contacts_per_particle"] = static_cast<double>(eng.stats().wall_contacts) / static_cast<double>(eng.particles().size());
  if (bed) j["settle_steps"] = settle_steps;
  if (bed) j["bed_reused"] = bed_reused;
  return j;
}

// Water-air two-phase steps (projection, MGPCG, VOF with momentum). The dam break is
// the Martin & Moyce case of cases/validation/dam-break.toml (and of the interFoam peer,
// benchmarks/peers/interfoam-dambreak.sh) run from rest to `end` s; the boxes are cubes with
// a water column of half their width and height collapsing, timed over `steps` steps
// after 10 warm-up steps.
nlohmann::json fluid_run(const std::string& name, const std::string& text, int steps, double end,
                         const std::string& case_file = "", const std::vector<std::string>& overrides = {}) {
  const CaseParameters p = case_file.empty() ? load_case_text(case_schema(), text, "bench-fluid")
                                             : load_case_file(case_schema(), case_file, overrides);
  const std::string scratch = (std::filesystem::temp_directory_path() / "demvof-bench").string();
  auto sim = make_simulation(p, scratch);
  geometry::add_geometry_modules(*sim, p);
  Simulation& s = *sim;
  s.start();
  const TwoPhaseFlow* fluid = nullptr;
  for (const auto& m : s.modules())
    if (auto* f = dynamic_cast<const TwoPhaseFlow*>(m.get())) fluid = f;
  if (end <= 0.0)
    for (int i = 0; i < 10; ++i) s.advance_one_step();  // warm-up: the column starts to move
  const ModuleTimers before = *fluid->part_timers();
  const double t_start = s.state().time;
  long taken = 0, iterations = 0;
  const auto t0 = Clock::now();
  while (end > 0.0 ? s.state().time < end - 1e-12 : taken < steps) {
    s.advance_one_step();
    ++taken;
    iterations += fluid->last_pressure_iterations();
  }
  const double wall = seconds_since(t0);
  const double cells = static_cast<double>(s.state().grid.cell_count());
  nlohmann::json j;
  j["name"] = name;
  j["cells"] = cells;
  j["steps"] = taken;
  j["wall_s"] = wall;
  j["cell_steps_per_s"] = cells * static_cast<double>(taken) / wall;
  j["sim_s_per_wall_h"] = (s.state().time - t_start) / wall * 3600.0;
  j["pressure_iterations_per_step"] = static_cast<double>(iterations) / static_cast<double>(taken);
  nlohmann::json share = nlohmann::json::object();
  for (const auto& [part, e] : fluid->part_timers()->entries()) {
    const auto it = before.entries().find(part);
    share[part] = (e.seconds - (it == before.entries().end() ? 0.0 : it->second.seconds)) / wall;
  }
  j["share"] = share;
  return j;
}

std::vector<nlohmann::json> bench_fluid(int box_cells, int steps, double dam_end) {
  std::vector<nlohmann::json> out;
  char text[1024];
  std::snprintf(text, sizeof text,
                "[domain]\nsize=[0.28575,0.05715,0.142875]\ncells=[100,20,50]\n[boundary]\nz_high=\"open\"\n"
                "[time]\nend=%g\n[flow]\nmodel=\"two_phase\"\n[interface]\nshape=\"box\"\nlower=[0,0,0]\n"
                "upper=[0.05715,0.05715,0.1143]\n[output]\nprogress_interval=1e9\n",
                dam_end);
  out.push_back(fluid_run("dam-break-100x20x50", text, 0, dam_end));
  for (int n : {box_cells / 2, box_cells}) {
    if (n < 8) continue;
    std::snprintf(text, sizeof text,
                  "[domain]\nsize=[0.1,0.1,0.1]\ncells=[%d,%d,%d]\n[boundary]\nz_high=\"open\"\n[time]\nend=10\n"
                  "[flow]\nmodel=\"two_phase\"\n[interface]\nshape=\"box\"\nlower=[0,0,0]\nupper=[0.05,0.1,0.05]\n"
                  "[output]\nprogress_interval=1e9\n",
                  n, n, n);
    out.push_back(fluid_run("box-" + std::to_string(n) + "^3", text, steps, 0.0));
  }
  return out;
}

// The projection's Poisson problem at density ratio 1000: a water sphere (radius 0.3 of
// the unit box) in air, beta = 1/rho_f, walls on five sides and p = 0 on the top, a
// smooth right-hand side; MGPCG against Eigen's incomplete-Cholesky CG, both from zero
// to the same relative residual 1e-8.
nlohmann::json bench_pressure(int n) {
  const Grid g({n, n, n}, 1.0 / n, Vec3::Zero(), {BoundaryKind::wall, BoundaryKind::wall, BoundaryKind::wall});
  std::array<PressureBoundary, 6> sides{};
  sides.fill(PressureBoundary::neumann);
  sides[5] = PressureBoundary::dirichlet;
  std::vector<double> rho = g.make_field(1.0), rhs = g.make_field(0.0);
  for (int k = -g.ghost(); k < n + g.ghost(); ++k)
    for (int j = -g.ghost(); j < n + g.ghost(); ++j)
      for (int i = -g.ghost(); i < n + g.ghost(); ++i) {
        const Vec3 x = g.cell_centre(i, j, k);
        rho[static_cast<std::size_t>(g.index(i, j, k))] = (x - Vec3(0.5, 0.5, 0.5)).norm() < 0.3 ? 1000.0 : 1.0;
        if (i >= 0 && j >= 0 && k >= 0 && i < n && j < n && k < n)
          rhs[static_cast<std::size_t>(g.index(i, j, k))] = std::sin(6.0 * x[0]) * std::cos(5.0 * x[1]) * (x[2] - 0.3);
      }
  std::array<std::vector<double>, 3> beta;
  for (int d = 0; d < 3; ++d) {
    beta[d] = g.make_field(0.0);
    for (std::size_t c = static_cast<std::size_t>(g.stride(d)); c < beta[d].size(); ++c)
      beta[d][c] = 2.0 / (rho[c] + rho[c - static_cast<std::size_t>(g.stride(d))]);
  }
  const FaceCoefficients b{&beta[0], &beta[1], &beta[2]};
  PressureSolver solver(g, sides, {});
  solver.set_coefficients(b);
  std::vector<double> p = g.make_field(0.0);
  auto t0 = Clock::now();
  const PressureSolveResult r = solver.solve(rhs, p);
  const double mg = seconds_since(t0);
  std::vector<double> q = g.make_field(0.0);
  t0 = Clock::now();
  const PressureSolveResult e = solve_reference_eigen(g, sides, b, rhs, q, 1e-8);
  const double eig = seconds_since(t0);
  double diff = 0.0, scale = 0.0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const auto c = static_cast<std::size_t>(g.index(i, j, k));
        diff = std::max(diff, std::abs(p[c] - q[c]));
        scale = std::max(scale, std::abs(q[c]));
      }
  nlohmann::json j;
  j["name"] = "pressure-" + std::to_string(n) + "^3";
  j["cells"] = static_cast<double>(g.cell_count());
  j["mgpcg_s"] = mg;
  j["mgpcg_iterations"] = r.iterations;
  j["eigen_ic_cg_s"] = eig;
  j["eigen_iterations"] = e.iterations;
  j["speedup_vs_eigen"] = eig / mg;
  j["max_difference_relative"] = diff / scale;
  return j;
}

// The paper's agitators: voxelising each tank at 4 and 2 mm (parts built once per case),
// and full two-phase steps of the flat baffled tank at 4 mm with the impeller turning at
// 400 rpm, with the share of the step spent imposing the rotating impeller.
std::vector<nlohmann::json> bench_stirred_tank(const std::string& cases_dir, int steps) {
  std::vector<nlohmann::json> out;
  for (const char* name : {"flat-unbaffled", "flat-baffled", "elliptical-unbaffled", "elliptical-baffled"})
    for (int n : {50, 100}) {
      const std::string file = cases_dir + "/" + name + ".toml";
      const std::string cells = "domain.cells=[" + std::to_string(n) + "," + std::to_string(n) + "," +
                                std::to_string(n * 13 / 10) + "]";
      // the fluid alone, laminar: the cases' particles, coupling and RSM are off
      const CaseParameters p = load_case_file(case_schema(), file,
                                              {cells, "particles.model=\"none\"", "coupling.model=\"none\"",
                                               "turbulence.model=\"laminar\""});
      const Grid g = make_grid(p);
      const auto t0 = Clock::now();
      const geometry::TankParts t = geometry::build_tank(p, g);
      const geometry::VoxelFractions v = geometry::voxelize_tank(t, g, static_cast<int>(p.integer("geometry.subsamples")));
      const double wall = seconds_since(t0);
      nlohmann::json j;
      j["name"] = std::string("voxelise-") + name + "-" + (n == 50 ? "4mm" : "2mm");
      j["cells"] = static_cast<double>(g.cell_count());
      j["wall_s"] = wall;
      j["cells_per_s"] = static_cast<double>(g.cell_count()) / wall;
      out.push_back(j);
      (void)v;
    }
  nlohmann::json run = fluid_run("flat-baffled-4mm-400rpm", "", steps, 0.0, cases_dir + "/flat-baffled.toml",
                                 {"output.progress_interval=1e9", "particles.model=\"none\"", "coupling.model=\"none\"",
                                  "turbulence.model=\"laminar\""});
  out.push_back(run);
  return out;
}
// Cost of each turbulence model per cell-step against laminar, on the flat unbaffled
// tank at 4 mm and 400 rpm after 10 warm-up steps (the flow is moving); laminar runs
// first and again last, so that the machine's drift shows in the same run.
std::vector<nlohmann::json> bench_turbulence(const std::string& cases_dir, int steps, const std::string& cells) {
  std::vector<nlohmann::json> out;
  double laminar = 0.0;
  for (const char* model : {"laminar", "k_epsilon", "rsm", "wale", "laminar"}) {
    std::vector<std::string> o = {"output.progress_interval=1e9", std::string("turbulence.model=\"") + model + "\"",
                                  "particles.model=\"none\"", "coupling.model=\"none\""};
    if (!cells.empty()) o.push_back("domain.cells=" + cells);
    nlohmann::json run = fluid_run(std::string("tank-") + model, "", steps, 0.0, cases_dir + "/flat-unbaffled.toml", o);
    const double rate = run["cell_steps_per_s"].get<double>();
    if (laminar == 0.0) laminar = rate;
    run["cost_vs_laminar"] = laminar / rate;
    out.push_back(run);
  }
  return out;
}
// Cost of the optional fluid forces on particles, on the paper's water entry (9600
// spheres, 12 x 12 x 48 cells) after 10 warm-up steps: drag alone first and again last
// (the machine's drift shows in the same run), then the local forces (virtual mass,
// torque, Magnus, Saffman-Mei), then the Basset history on top of them, then drag with
// the self-induced-velocity correction (its cost is in the coupling's once-per-fluid-step
// work, so the whole step's wall time is compared too). Throughput is particle sub-steps
// per second of the DEM module (which evaluates every force).
std::vector<nlohmann::json> bench_coupling(const std::string& cases_dir, int steps) {
  std::vector<nlohmann::json> out;
  const std::vector<std::string> local = {"coupling.virtual_mass=true", "coupling.torque=true", "coupling.magnus=true",
                                          "coupling.saffman=true"};
  struct Variant {
    const char* name;
    std::vector<std::string> overrides;
  };
  std::vector<std::string> with_basset = local;
  with_basset.push_back("coupling.basset=true");
  const std::vector<Variant> variants = {{"water-entry-drag", {}},
                                         {"water-entry-local-forces", local},
                                         {"water-entry-basset", with_basset},
                                         {"water-entry-self-induced", {"coupling.self_induced_correction=true"}},
                                         {"water-entry-drag", {}}};
  double base = 0.0, base_wall = 0.0;
  for (const auto& v : variants) {
    std::vector<std::string> o = v.overrides;
    o.push_back("output.progress_interval=1e9");
    const CaseParameters p = load_case_file(case_schema(), cases_dir + "/water-entry.toml", o);
    auto sim = make_simulation(p, (std::filesystem::temp_directory_path() / "demvof-bench").string());
    Simulation& s = *sim;
    s.start();
    for (int i = 0; i < 10; ++i) s.advance_one_step();
    const DemModule* dem_module = nullptr;
    for (const auto& m : s.modules())
      if (auto* d = dynamic_cast<const DemModule*>(m.get())) dem_module = d;
    const double dem_before = s.timers().entries().at("dem").seconds;
    const long steps_before = dem_module->steps_taken();
    const auto t0 = Clock::now();
    for (int i = 0; i < steps; ++i) s.advance_one_step();
    const double wall = seconds_since(t0);
    const double dem = s.timers().entries().at("dem").seconds - dem_before;
    const long sub_steps = dem_module->steps_taken() - steps_before;
    nlohmann::json j;
    j["name"] = v.name;
    j["particles"] = 9600.0;
    j["steps"] = steps;
    j["wall_s"] = wall;
    j["dem_s"] = dem;
    j["dem_share"] = dem / wall;
    j["particle_steps_per_s"] = 9600.0 * static_cast<double>(sub_steps) / dem;
    if (base == 0.0) base = dem, base_wall = wall;
    j["dem_cost_vs_drag"] = dem / base;
    j["wall_cost_vs_drag"] = wall / base_wall;
    j["dem_steps"] = static_cast<double>(sub_steps);
    if (const auto* h = dem_module->engine().basset()) j["basset_modes"] = static_cast<double>(h->kernel().modes());
    out.push_back(j);
  }
  return out;
}
}  // namespace

int run_bench(const BenchOptions& o) {
  if (o.name == "catalyst") return run_catalyst_bench(o);
  if (o.name != "vof" && o.name != "dem" && o.name != "fluid" && o.name != "pressure" && o.name != "stirred-tank" &&
      o.name != "turbulence" && o.name != "coupling") {
    std::fprintf(stderr, "demvof: error: unknown benchmark '%s' (known: vof, dem, fluid, pressure, stirred-tank, turbulence, coupling, catalyst)\n",
                 o.name.c_str());
    return kExitBadInput;
  }
  // Without --threads: 1 thread and every count up to the cores, in this one run, so the
  // speed-up is measured against a baseline taken on the same machine at the same time.
  std::vector<int> counts;
  if (o.threads > 0) {
    counts.push_back(o.threads);
  } else {
    for (int t = 1; t <= max_threads(); t *= 2) counts.push_back(t);
    if (counts.back() != max_threads()) counts.push_back(max_threads());
  }
  nlohmann::json out;
  out["benchmarks"] = nlohmann::json::array();
  double base = 0.0;
  for (int t : counts) {
    set_threads(t);
    if (o.name == "vof") {
      nlohmann::json b = bench_vof(o.cells, o.steps);
      b["threads"] = t;
      if (base == 0.0) base = b["cell_steps_per_s"].get<double>();
      b["speedup_vs_first"] = b["cell_steps_per_s"].get<double>() / base;
      out["benchmarks"].push_back(b);
    } else if (o.name == "stirred-tank") {
      for (nlohmann::json b : bench_stirred_tank(std::string(DEMVOF_SOURCE_DIR) + "/cases/stirred-tank", o.steps_set ? o.steps : 10)) {
        b["threads"] = t;
        out["benchmarks"].push_back(b);
      }
    } else if (o.name == "turbulence") {
      const std::string cells = o.cells_set ? "[" + std::to_string(o.cells) + "," + std::to_string(o.cells) + "," + std::to_string(o.cells * 13 / 10) + "]" : "";
      for (nlohmann::json b : bench_turbulence(std::string(DEMVOF_SOURCE_DIR) + "/cases/stirred-tank", o.steps_set ? o.steps : 20, cells)) {
        b["threads"] = t;
        out["benchmarks"].push_back(b);
      }
    } else if (o.name == "coupling") {
      for (nlohmann::json b : bench_coupling(std::string(DEMVOF_SOURCE_DIR) + "/cases/validation", o.steps_set ? o.steps : 20)) {
        b["threads"] = t;
        out["benchmarks"].push_back(b);
      }
    } else if (o.name == "pressure") {
      for (int n : {o.cells_set ? o.cells / 2 : 32, o.cells_set ? o.cells : 64}) {
        nlohmann::json b = bench_pressure(n);
        b["threads"] = t;
        out["benchmarks"].push_back(b);
      }
    } else if (o.name == "fluid") {
      for (nlohmann::json b : bench_fluid(o.cells_set ? o.cells : 128, o.steps_set ? o.steps : 10, o.end_time)) {
        b["threads"] = t;
        out["benchmarks"].push_back(b);
      }
    } else {
      for (bool bed : {false, true}) {
        if ((bed && o.phase == "dilute") || (!bed && o.phase == "bed")) continue;
        nlohmann::json b = bench_dem(o.particles, o.steps, bed, o.bed_state);
        b["threads"] = t;
        out["benchmarks"].push_back(b);
      }
    }
  }
  out["threads"] = counts.back();
  if (o.json) {
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    for (const auto& b : out["benchmarks"]) {
      if (b.contains("cells_per_s")) {
        std::printf("%-34s %2d threads  %.3f s  (%g cells, %.3g cells/s)\n", b["name"].get<std::string>().c_str(),
                    b["threads"].get<int>(), b["wall_s"].get<double>(), b["cells"].get<double>(), b["cells_per_s"].get<double>());
      } else if (b.contains("mgpcg_s")) {
        std::printf("%-14s %2d threads  MGPCG %.3f s (%d it)  Eigen IC-CG %.3f s (%d it)  x%.0f  max |p_mg - p_eigen| / max |p| %.1e\n",
                    b["name"].get<std::string>().c_str(), b["threads"].get<int>(), b["mgpcg_s"].get<double>(),
                    b["mgpcg_iterations"].get<int>(), b["eigen_ic_cg_s"].get<double>(), b["eigen_iterations"].get<int>(),
                    b["speedup_vs_eigen"].get<double>(), b["max_difference_relative"].get<double>());
      } else if (b.contains("share")) {
        std::printf("%-22s %2d threads  %.3e cell-steps/s  %.3g sim s/wall h  %.1f MGPCG it/step  (%g cells, %d steps, %.2f s)  share:",
                    b["name"].get<std::string>().c_str(), b["threads"].get<int>(), b["cell_steps_per_s"].get<double>(),
                    b["sim_s_per_wall_h"].get<double>(), b["pressure_iterations_per_step"].get<double>(),
                    b["cells"].get<double>(), b["steps"].get<int>(), b["wall_s"].get<double>());
        for (const auto& [part, v] : b["share"].items()) std::printf(" %s %.0f%%", part.c_str(), 100.0 * v.get<double>());
        if (b.contains("cost_vs_laminar")) std::printf("  cost x%.2f laminar", b["cost_vs_laminar"].get<double>());
        std::printf("\n");
      } else if (b.contains("dem_cost_vs_drag")) {
        std::printf("%-26s %2d threads  %.3e particle-steps/s  DEM x%.2f, step x%.2f of drag alone  (%d fluid steps, %g DEM steps, DEM %.0f %% of %.2f s)",
                    b["name"].get<std::string>().c_str(), b["threads"].get<int>(), b["particle_steps_per_s"].get<double>(),
                    b["dem_cost_vs_drag"].get<double>(), b["wall_cost_vs_drag"].get<double>(), b["steps"].get<int>(), b["dem_steps"].get<double>(),
                    100.0 * b["dem_share"].get<double>(), b["wall_s"].get<double>());
        if (b.contains("basset_modes")) std::printf("  %g Basset modes", b["basset_modes"].get<double>());
        std::printf("\n");
      } else if (b.contains("cell_steps_per_s"))
        std::printf("%-24s %2d threads  %.3e cell-steps/s  x%.2f  (%g cells, %d steps, %.3f s)\n",
                    b["name"].get<std::string>().c_str(), b["threads"].get<int>(), b["cell_steps_per_s"].get<double>(),
                    b["speedup_vs_first"].get<double>(), b["cells"].get<double>(), b["steps"].get<int>(),
                    b["wall_s"].get<double>());
      else
        std::printf("%-8s %2d threads  %.3e particle-steps/s  (%g particles, %.2f contacts each, %d steps, %.3f s)\n",
                    b["name"].get<std::string>().c_str(), b["threads"].get<int>(),
                    b["particle_steps_per_s"].get<double>(), b["particles"].get<double>(),
                    b["contacts_per_particle"].get<double>(), b["steps"].get<int>(), b["wall_s"].get<double>());
    }
  }
  return kExitOk;
}

}  // namespace demvof::app
