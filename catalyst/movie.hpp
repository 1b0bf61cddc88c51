#pragma once
// Movies from a run's image series, with ffmpeg when it is installed (it is optional:
// the project never needs it).
#include <string>
#include <vector>

namespace demvof::catalyst {

/// For each series NAME_<step>.png in `image_dir`, write NAME.mp4 into `movie_dir`
/// (H.264, `fps` frames per second, frames in step order). Returns the movies written;
/// without ffmpeg, none (and says so once on stderr).
std::vector<std::string> assemble_movies(const std::string& image_dir, const std::string& movie_dir, double fps);

}  // namespace demvof::catalyst
