#include "catalyst/movie.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <regex>

namespace demvof::catalyst {

namespace fs = std::filesystem;

std::vector<std::string> assemble_movies(const std::string& image_dir, const std::string& movie_dir, double fps) {
  std::vector<std::string> written;
  if (!fs::is_directory(image_dir)) return written;
  if (std::system("command -v ffmpeg > /dev/null 2>&1") != 0) {
    std::fprintf(stderr, "catalyst: ffmpeg is not installed; no movies (the images are in %s)\n", image_dir.c_str());
    return written;
  }
  // series name -> its frames; the step numbers are zero-padded, so name order is time order
  const std::regex frame(R"((.+)_(\d{6,})\.png)");
  std::map<std::string, std::vector<std::string>> series;
  for (const auto& e : fs::directory_iterator(image_dir)) {
    std::smatch m;
    const std::string name = e.path().filename().string();
    if (std::regex_match(name, m, frame)) series[m[1]].push_back(e.path().string());
  }
  fs::create_directories(movie_dir);
  for (auto& [name, frames] : series) {
    if (frames.size() < 2) continue;
    std::sort(frames.begin(), frames.end());
    const std::string list = movie_dir + "/" + name + ".frames.txt";
    if (FILE* f = std::fopen(list.c_str(), "w")) {
      for (const auto& p : frames) std::fprintf(f, "file '%s'\nduration %.6f\n", p.c_str(), 1.0 / fps);
      std::fclose(f);
    }
    const std::string out = movie_dir + "/" + name + ".mp4";
    // even frame sizes for yuv420p; the concat list keeps the frames' order
    const std::string cmd = "ffmpeg -y -loglevel error -f concat -safe 0 -i '" + list +
                            "' -vf 'pad=ceil(iw/2)*2:ceil(ih/2)*2' -c:v libx264 -pix_fmt yuv420p -r " +
                            std::to_string(static_cast<int>(fps)) + " '" + out + "'";
    if (std::system(cmd.c_str()) == 0) written.push_back(out);
    else std::fprintf(stderr, "catalyst: ffmpeg could not make %s\n", out.c_str());
    fs::remove(list);
  }
  return written;
}

}  // namespace demvof::catalyst
