// dome encode: GPD-format grasp images for hand frames listed in a JSON file.
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "dome/encoders/frames_io.hpp"
#include "dome/encoders/grasp_image.hpp"

namespace dome::cli {
namespace {

const char* kUsage =
    "usage: dome encode --cloud CLOUD.pcd --frames FRAMES.json --channels 15|12|3|4 --out RAW.u8\n"
    "                   [--png GRID.png] [--png-rows N] [--threads N] [--camera X,Y,Z]\n"
    "                   [--normals-radius R]\n"
    "  Encodes the hand frames of FRAMES.json (per candidate: sample, orientation, bottom,\n"
    "  top, center; like GPD fixtures' frames.json) into 60x60 8-bit images, HWC, one after\n"
    "  another (GPD's cv::Mat layout). A cloud with normal_x/y/z fields is used as it is;\n"
    "  otherwise normals are estimated (PCL, radius 0.03) and flipped toward the camera\n"
    "  (default 0,0,0). --png writes the channels as a grid (one row per candidate).\n";

Eigen::Vector3d parse_point(const std::string& text) {
  std::stringstream ss(text);
  Eigen::Vector3d p;
  char c1 = 0, c2 = 0;
  if (!(ss >> p.x() >> c1 >> p.y() >> c2 >> p.z()) || c1 != ',' || c2 != ',' || !p.allFinite())
    throw Error("--camera must be X,Y,Z, got " + text);
  return p;
}

int run(const Args& args) {
  ArgParser p(args, kUsage);
  const std::string cloud_path = p.option("--cloud"), frames_path = p.option("--frames");
  const std::string channels_text = p.option("--channels"), out = p.option("--out");
  const std::string png = p.option("--png");
  const int png_rows = std::stoi(p.option("--png-rows", "8"));
  const int threads = std::stoi(p.option("--threads", "1"));
  const Eigen::Vector3d camera = parse_point(p.option("--camera", "0,0,0"));
  const double radius = std::stod(p.option("--normals-radius", "0.03"));
  p.finish();
  if (cloud_path.empty() || frames_path.empty() || channels_text.empty() || out.empty())
    throw Error(std::string("--cloud, --frames, --channels and --out are required\n") + kUsage);
  if (threads < 1 || threads > 256) throw Error("--threads must be in 1..256");
  const GraspImageKind kind = grasp_image_kind_from_channels(std::stoi(channels_text));

  const LoadedCloud loaded = load_pcd_with_normals(cloud_path, camera, radius, threads);
  const EncoderCloud cloud(loaded.cloud, {camera});
  const std::vector<HandFrame> frames = read_frames_json(frames_path);
  if (frames.empty()) throw Error("frames: " + frames_path + " lists no candidates");
  const GraspImageEncoder encoder(kind);
  Tensor batch({static_cast<int>(frames.size()), encoder.channels(), encoder.image_size(),
                encoder.image_size()});
  std::vector<cv::Mat> images;
  const GraspEncodeStats stats = encoder.encode(cloud, frames, batch, threads, &images);
  write_gpd_images(out, images);
  if (!png.empty()) write_png(png, channel_grid(images, png_rows, 2));

  const CloudStats& cs = cloud.stats();
  std::cout << "cloud " << cloud_path << ": " << cs.input_points << " points ("
            << (loaded.had_normals ? "normals from the file" : "normals estimated") << "), "
            << cs.nonfinite_points << " non-finite and " << cs.zero_normals
            << " zero normals skipped\n";
  std::cout << "wrote " << out << ": " << frames.size() << " images, " << encoder.channels()
            << " channels (" << grasp_image_kind_name(kind) << "), " << stats.empty_candidates
            << " empty (zero image)\n";
  for (size_t n = 0; n < stats.empty.size(); ++n)
    if (stats.empty[n]) std::cout << "  candidate " << n << ": no points in its closing region\n";
  if (!png.empty()) std::cout << "wrote " << png << "\n";
  return kExitOk;
}

Register reg("encode", {"encode hand frames as GPD-format grasp images", kUsage, &run});

}  // namespace
}  // namespace dome::cli
