// Workloads shared by the encoder benchmarks (bench/encoders_bench.cpp and the
// `encoders` suite of dome bench): the GPD krylon fixture's cloud and its 64
// hand frames (reused to fill the batch), and a dense synthetic scene of
// 100k points with generated frames.
#pragma once

#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "dome/encoders/cloud.hpp"
#include "dome/encoders/frames_io.hpp"
#include "dome/encoders/proposal_maps.hpp"
#include "dome/encoders/synthetic_scene.hpp"

namespace dome::bench {

struct EncoderWorkload {
  std::string scene, note;
  std::unique_ptr<EncoderCloud> cloud;
  Eigen::Matrix3Xf points, normals;
  std::vector<HandFrame> frames;         // `batch` candidates
  std::vector<Eigen::Vector3d> samples;  // proposal-crop sample points
  ProposalEncoderParams proposal;
};

// ../shared: $DOME_SHARED_DIR, else the usual places relative to the working
// directory and to a build directory inside a worktree.
inline std::string find_shared_dir() {
  if (const char* env = std::getenv("DOME_SHARED_DIR")) return env;
  for (const char* dir : {"../shared", "../../shared", "/work/shared"})
    if (std::ifstream(std::string(dir) + "/fixtures/gpd-krylon/frames.json")) return dir;
  return "";
}

// nullptr if the fixture is absent.
inline std::unique_ptr<EncoderWorkload> krylon_workload(int batch) {
  const std::string dir = find_shared_dir();
  if (dir.empty()) return nullptr;
  const std::string base = dir + "/fixtures/gpd-krylon/";
  std::ifstream in(base + "krylon_preprocessed_normals.f32", std::ios::binary);
  in.seekg(0, std::ios::end);
  const size_t n = static_cast<size_t>(in.tellg()) / (6 * sizeof(float));
  if (n == 0) return nullptr;
  in.seekg(0);
  std::vector<float> f(n * 6);
  in.read(reinterpret_cast<char*>(f.data()),
          static_cast<std::streamsize>(f.size() * sizeof(float)));
  auto w = std::make_unique<EncoderWorkload>();
  w->points.resize(3, n);
  w->normals.resize(3, n);
  for (size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) {
      w->points(k, i) = f[i * 6 + k];
      w->normals(k, i) = f[i * 6 + 3 + k];
    }
  w->cloud = std::make_unique<EncoderCloud>(w->points, w->normals);
  const std::vector<HandFrame> fixture = read_frames_json(base + "frames.json");
  for (int i = 0; i < batch; ++i) w->frames.push_back(fixture[i % fixture.size()]);
  w->scene = "krylon-fixture";
  w->note = "the fixture's 64 GPD candidates (64 hand sets), reused to fill the batch";
  for (size_t i = 0; i < 4096; ++i)
    w->samples.push_back(w->points.col((i * 7919) % n).cast<double>());
  w->proposal.cube_extent = 0.3;
  w->proposal.metres_per_pixel = 0.0025;
  w->proposal.point_of_interest = w->points.rowwise().mean().cast<double>();
  return w;
}

inline std::unique_ptr<EncoderWorkload> synthetic_workload(int batch) {
  auto w = std::make_unique<EncoderWorkload>();
  const SyntheticScene s = synthetic_scene(100000, 6, 7);
  w->points = s.points;
  w->normals = s.normals;
  w->cloud = std::make_unique<EncoderCloud>(s.points, s.normals);
  w->frames = synthetic_frames(s, batch, 8);
  w->scene = "synthetic-100k";
  w->note = "100k points (table + 6 cylinders), random frames at scene points";
  for (size_t i = 0; i < 4096; ++i)
    w->samples.push_back(s.points.col((i * 7919) % s.points.cols()).cast<double>());
  w->proposal.cube_extent = 0.6;
  w->proposal.metres_per_pixel = 0.0025;
  w->proposal.point_of_interest = Eigen::Vector3d(0, 0, 0.55);
  return w;
}

}  // namespace dome::bench
