#include "io/catalyst_keys.hpp"

namespace demvof {

const std::vector<std::string>& builtin_pipelines() {
  static const std::vector<std::string> names{"free_surface", "mid_slice", "top_view", "chart"};
  return names;
}

void register_catalyst_keys(Schema& s) {
  s.add_section("catalyst",
                "In-situ visualisation with ParaView Catalyst: images with `demvof run CASE --images`, live "
                "inspection with `--live`. Without either flag these keys are checked but nothing is rendered.");
  s.add({.key = "catalyst.pipelines", .type = ValueType::string_list,
         .description = "Built-in pipelines to run: free_surface (alpha = 0.5 contour, particles coloured by initial "
                        "band), mid_slice (vertical mid-plane velocity with in-plane vectors), top_view (free surface "
                        "seen from above, coloured by height), chart (running RSD and vortex depth)",
         .default_value = Value{builtin_pipelines()}, .choices = builtin_pipelines()});
  s.add({.key = "catalyst.scripts", .type = ValueType::string_list,
         .description = "Own Catalyst scripts (ParaView's version-2 format, as File > Save Catalyst State writes "
                        "them), relative to the case file; their sources named fluid, particles, vessel, impeller "
                        "or history receive the run's data",
         .default_value = Value{std::vector<std::string>{}}});
  s.add({.key = "catalyst.interval", .type = ValueType::real, .dim = Dimension::time,
         .description = "Simulated time between pipeline executions (images, live updates)",
         .default_value = Value{0.1}, .min = 0.0, .min_exclusive = true});
  s.add({.key = "catalyst.image_width", .type = ValueType::integer, .description = "Image width of the built-in pipelines, pixels",
         .default_value = Value{1024L}, .min = 64, .max = 8192});
  s.add({.key = "catalyst.image_height", .type = ValueType::integer, .description = "Image height of the built-in pipelines, pixels",
         .default_value = Value{576L}, .min = 64, .max = 8192});
  s.add({.key = "catalyst.extract_interval", .type = ValueType::real, .dim = Dimension::time,
         .description = "Simulated time between VTK extracts (the surfaces, slices and particles the built-in "
                        "pipelines draw, written next to the images in extracts/); 0: none",
         .default_value = Value{0.0}, .min = 0.0});
  s.add({.key = "catalyst.movie", .type = ValueType::boolean,
         .description = "At the end of an --images run, assemble each pipeline's images into an MP4 when ffmpeg is installed",
         .default_value = Value{true}});
}

}  // namespace demvof
