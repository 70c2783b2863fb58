#include "dome/encoders/frames_io.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/io/pcd_io.h>
#include <pcl/search/kdtree.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "dome/engine/error.hpp"

namespace dome {

namespace {

double number(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_number())
    throw Error(where + ": missing number `" + key + "`");
  return j[key].get<double>();
}

}  // namespace

std::vector<HandFrame> read_frames_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("frames: cannot open " + path);
  nlohmann::json doc;
  try {
    in >> doc;
  } catch (const std::exception& e) {
    throw Error("frames: " + path + " is not valid JSON: " + e.what());
  }
  const nlohmann::json* list = &doc;
  if (doc.is_object()) {
    if (!doc.contains("candidates")) throw Error("frames: " + path + " has no `candidates` array");
    list = &doc["candidates"];
  }
  if (!list->is_array()) throw Error("frames: " + path + ": candidates must be an array");
  std::vector<HandFrame> frames;
  for (size_t n = 0; n < list->size(); ++n) {
    const nlohmann::json& c = (*list)[n];
    const std::string where = "frames: " + path + ": candidate " + std::to_string(n);
    if (!c.is_object()) throw Error(where + " is not an object");
    HandFrame f;
    if (!c.contains("sample") || !c["sample"].is_array() || c["sample"].size() != 3)
      throw Error(where + ": `sample` must be 3 numbers");
    if (!c.contains("orientation") || !c["orientation"].is_array() || c["orientation"].size() != 3)
      throw Error(where + ": `orientation` must be 3 rows of 3 numbers");
    for (int k = 0; k < 3; ++k) {
      if (!c["sample"][k].is_number()) throw Error(where + ": `sample` must be 3 numbers");
      f.sample[k] = c["sample"][k].get<double>();
      const auto& row = c["orientation"][k];
      if (!row.is_array() || row.size() != 3)
        throw Error(where + ": `orientation` must be 3 rows of 3 numbers");
      for (int j = 0; j < 3; ++j) {
        if (!row[j].is_number()) throw Error(where + ": `orientation` must be numbers");
        f.rotation(k, j) = row[j].get<double>();
      }
    }
    f.bottom = number(c, "bottom", where);
    f.top = number(c, "top", where);
    f.center = number(c, "center", where);
    try {
      f.validate();
    } catch (const Error& e) {
      throw Error(where + ": " + e.what());
    }
    frames.push_back(f);
  }
  return frames;
}

void write_gpd_images(const std::string& path, const std::vector<cv::Mat>& images) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw Error("cannot write " + path);
  for (const cv::Mat& m : images) {
    const cv::Mat c = m.isContinuous() ? m : m.clone();
    out.write(reinterpret_cast<const char*>(c.data),
              static_cast<std::streamsize>(c.total() * c.elemSize()));
  }
  if (!out) throw Error("write failed: " + path);
}

std::vector<cv::Mat> read_gpd_images(const std::string& path, int channels, int size) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open " + path);
  in.seekg(0, std::ios::end);
  const size_t bytes = static_cast<size_t>(in.tellg());
  in.seekg(0);
  const size_t per = static_cast<size_t>(size) * size * channels;
  if (per == 0 || bytes % per != 0)
    throw Error(path + ": size " + std::to_string(bytes) + " is not a multiple of " +
                std::to_string(per) + " (" + std::to_string(channels) + " channels)");
  std::vector<cv::Mat> images(bytes / per);
  for (auto& m : images) {
    m.create(size, size, CV_8UC(channels));
    in.read(reinterpret_cast<char*>(m.data), static_cast<std::streamsize>(per));
  }
  return images;
}

cv::Mat channel_grid(const std::vector<cv::Mat>& images, int max_rows, int scale) {
  if (images.empty()) throw Error("channel grid: no images");
  const int rows = std::min<int>(max_rows, static_cast<int>(images.size()));
  const int C = images[0].channels(), H = images[0].rows * scale, W = images[0].cols * scale;
  const int gap = 2;
  cv::Mat grid(rows * (H + gap) + gap, C * (W + gap) + gap, CV_8UC1, cv::Scalar(128));
  for (int r = 0; r < rows; ++r) {
    std::vector<cv::Mat> planes;
    cv::split(images[r], planes);
    for (int c = 0; c < C; ++c) {
      cv::Mat tile;
      cv::resize(planes[c], tile, cv::Size(W, H), 0, 0, cv::INTER_NEAREST);
      tile.copyTo(grid(cv::Rect(gap + c * (W + gap), gap + r * (H + gap), W, H)));
    }
  }
  return grid;
}

void write_png(const std::string& path, const cv::Mat& image) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, image);
  } catch (const cv::Exception& e) {
    throw Error("cannot write PNG " + path + ": " + e.what());
  }
  if (!ok) throw Error("cannot write PNG " + path);
}

LoadedCloud load_pcd_with_normals(const std::string& path, const Eigen::Vector3d& camera,
                                  double normals_radius, int threads) {
  pcl::PCLPointCloud2 blob;
  pcl::PCDReader reader;
  if (!std::ifstream(path)) throw Error("cloud: cannot open " + path);
  if (reader.read(path, blob) < 0) throw Error("cloud: " + path + " is not a readable PCD file");
  bool has_xyz[3] = {false, false, false}, has_normal = false;
  for (const auto& f : blob.fields) {
    if (f.name == "x") has_xyz[0] = true;
    if (f.name == "y") has_xyz[1] = true;
    if (f.name == "z") has_xyz[2] = true;
    if (f.name == "normal_x") has_normal = true;
  }
  if (!has_xyz[0] || !has_xyz[1] || !has_xyz[2])
    throw Error("cloud: " + path + " has no x/y/z fields");
  LoadedCloud out;
  if (has_normal) {
    pcl::fromPCLPointCloud2(blob, out.cloud);
    out.had_normals = true;
    return out;
  }
  if (!(normals_radius > 0)) throw Error("cloud: normals radius must be positive");
  pcl::PointCloud<pcl::PointXYZ>::Ptr xyz(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::fromPCLPointCloud2(blob, *xyz);
  // Drop non-finite points first: PCL's search tree rejects them.
  pcl::PointCloud<pcl::PointXYZ>::Ptr finite(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : *xyz)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) finite->push_back(p);
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> ne(threads);
  ne.setInputCloud(finite);
  ne.setSearchMethod(
      pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
  ne.setRadiusSearch(normals_radius);
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);
  out.cloud.resize(finite->size());
  for (size_t i = 0; i < finite->size(); ++i) {
    auto& q = out.cloud[i];
    const auto& p = (*finite)[i];
    q.x = p.x;
    q.y = p.y;
    q.z = p.z;
    Eigen::Vector3f n(normals[i].normal_x, normals[i].normal_y, normals[i].normal_z);
    // Toward the camera: n . (p - camera) < 0, as GPD orients them.
    const Eigen::Vector3f view = p.getVector3fMap() - camera.cast<float>();
    if (n.allFinite() && n.dot(view) > 0) n = -n;
    q.normal_x = n.x();
    q.normal_y = n.y();
    q.normal_z = n.z();
    q.curvature = normals[i].curvature;
  }
  out.had_normals = false;
  return out;
}

}  // namespace dome
