// Profiles of the plane channel at Re_tau = 395 for docs/validation.md section 9: one CSV
// row per cell of the lower half, for the k-epsilon and the RSM, then the DNS rows of
// Moser, Kim & Mansour (1999). Read by scripts/validation/turbulence_validation.py.
#include <cstdio>
#include <filesystem>

#include "../channel_profile.hpp"

int main(int argc, char** argv) {
  using namespace demvof;
  const double end = argc > 1 ? std::atof(argv[1]) : 150.0;
  const std::string scratch = (std::filesystem::temp_directory_path() / "demvof-turbulence-report").string();
  std::printf("source,y_plus,u_plus,uu,vv,ww,uv,bulk_plus\n");
  for (const char* model : {"k_epsilon", "rsm"}) {
    const ChannelProfile r = run_channel(scratch, model, end);
    for (std::size_t m = 0; m < r.y_plus.size(); ++m) {
      const bool rsm = !r.uu.empty();
      std::printf("%s,%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f\n", model, r.y_plus[m], r.u_plus[m], rsm ? r.uu[m] : NAN, rsm ? r.vv[m] : NAN,
                  rsm ? r.ww[m] : NAN, rsm ? r.uv[m] : NAN, r.bulk_plus);
    }
  }
  for (const DnsRow& d : kMkm395)
    std::printf("dns,%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f\n", d.y_plus, d.u_plus, d.uu, d.vv, d.ww, d.uv, kMkmBulk);
  return 0;
}
