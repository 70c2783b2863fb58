#include "dome/sim/depth_camera.hpp"

#include <embree3/rtcore.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "dome/engine/error.hpp"
#include "dome/engine/thread_pool.hpp"

namespace dome::sim {

CameraIntrinsics CameraIntrinsics::from_fov(int width, int height, double horizontal_fov_deg) {
  if (!(horizontal_fov_deg > 0 && horizontal_fov_deg < 179))
    throw Error("camera: horizontal field of view must be in (0, 179) degrees");
  CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = k.fy = (width / 2.0) / std::tan(horizontal_fov_deg * M_PI / 360.0);
  k.cx = (width - 1) / 2.0;
  k.cy = (height - 1) / 2.0;
  k.validate();
  return k;
}

void CameraIntrinsics::validate() const {
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
    throw Error("camera: image size must be in 1..16384");
  if (!(fx > 0 && fy > 0) || !std::isfinite(cx) || !std::isfinite(cy))
    throw Error("camera: focal lengths must be positive and the principal point finite");
}

Eigen::Isometry3d DepthCamera::look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                                       const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(up);  // image right
  if (x.norm() < 1e-9) x = z.unitOrthogonal();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);  // image down
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = y;
  pose.linear().col(2) = z;
  pose.translation() = eye;
  return pose;
}

bool DepthCamera::project(const Eigen::Vector3d& world, Eigen::Vector2d& pixel) const {
  const Eigen::Vector3d c = pose.inverse() * world;
  if (c.z() <= 1e-9) return false;
  pixel = {intrinsics.fx * c.x() / c.z() + intrinsics.cx,
           intrinsics.fy * c.y() / c.z() + intrinsics.cy};
  return true;
}

size_t DepthView::valid_points() const {
  size_t n = 0;
  for (int t : triangle) n += t >= 0;
  return n;
}

struct RayCaster::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
};

RayCaster::RayCaster(const TriangleMesh& mesh) : impl_(new Impl), mesh_(mesh) {
  mesh_.validate();
  if (mesh_.triangles.empty()) throw Error("ray caster: the mesh has no triangles");
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device) throw Error("ray caster: Embree device creation failed");
  impl_->scene = rtcNewScene(impl_->device);
  // Watertight traversal: rays must not slip between adjacent triangles.
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                        RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                        mesh_.vertices.size()));
  for (size_t i = 0; i < mesh_.vertices.size(); ++i)
    for (int k = 0; k < 3; ++k) v[3 * i + static_cast<size_t>(k)] = mesh_.vertices[i][k];
  auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0,
                                                             RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                                             mesh_.triangles.size()));
  for (size_t t = 0; t < mesh_.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      idx[3 * t + static_cast<size_t>(k)] = static_cast<unsigned>(mesh_.triangles[t][k]);
  rtcCommitGeometry(geom);
  rtcAttachGeometry(impl_->scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(impl_->scene);
}

RayCaster::~RayCaster() {
  if (impl_->scene) rtcReleaseScene(impl_->scene);
  if (impl_->device) rtcReleaseDevice(impl_->device);
}

double RayCaster::cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                       int* triangle) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(origin.x());
  rh.ray.org_y = static_cast<float>(origin.y());
  rh.ray.org_z = static_cast<float>(origin.z());
  rh.ray.dir_x = static_cast<float>(direction.x());
  rh.ray.dir_y = static_cast<float>(direction.y());
  rh.ray.dir_z = static_cast<float>(direction.z());
  rh.ray.tnear = 0.f;
  rh.ray.tfar = std::numeric_limits<float>::infinity();
  rh.ray.time = 0.f;
  // Debian's Embree is built with ray masks: a zero mask hits nothing.
  rh.ray.mask = static_cast<unsigned>(-1);
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
    if (triangle) *triangle = -1;
    return std::numeric_limits<double>::infinity();
  }
  if (triangle) *triangle = static_cast<int>(rh.hit.primID);
  return rh.ray.tfar;
}

DepthView RayCaster::render(const DepthCamera& camera, int threads) const {
  const CameraIntrinsics& k = camera.intrinsics;
  k.validate();
  const DepthNoise& noise = camera.noise;
  DepthView view;
  const size_t pixels = static_cast<size_t>(k.width) * static_cast<size_t>(k.height);
  view.cloud.width = static_cast<uint32_t>(k.width);
  view.cloud.height = static_cast<uint32_t>(k.height);
  view.cloud.is_dense = false;
  view.cloud.points.resize(pixels);
  view.triangle.assign(pixels, -1);
  view.depth.assign(pixels, 0.f);
  const Eigen::Matrix3d rot = camera.pose.linear();
  const Eigen::Vector3d eye = camera.pose.translation();
  const double cos_max_incidence = std::cos(noise.max_incidence_deg * M_PI / 180.0);
  const float nan = std::numeric_limits<float>::quiet_NaN();

  ThreadPool pool(threads);
  pool.parallel_for(k.height, [&](int row, int) {
    // One generator per row, seeded from (seed, row): the noise does not
    // depend on the thread count.
    std::mt19937_64 rng(noise.seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(row));
    std::normal_distribution<double> gauss(0.0, 1.0);
    for (int col = 0; col < k.width; ++col) {
      const size_t i =
          static_cast<size_t>(row) * static_cast<size_t>(k.width) + static_cast<size_t>(col);
      auto& p = view.cloud.points[i];
      p.x = p.y = p.z = p.normal_x = p.normal_y = p.normal_z = nan;
      p.curvature = 0.f;
      const Eigen::Vector3d ray_cam((col - k.cx) / k.fx, (row - k.cy) / k.fy, 1.0);
      const Eigen::Vector3d dir = (rot * ray_cam).normalized();
      int tri = -1;
      const double t = cast(eye, dir, &tri);
      if (tri < 0) continue;
      Eigen::Vector3d n = mesh_.face_normal(static_cast<size_t>(tri)).cast<double>();
      // A hit on a triangle's back means the ray entered a closed mesh
      // through a crack or saw an open mesh from behind: no sensor return.
      if (n.dot(dir) > 0) continue;
      if (-n.dot(dir) < cos_max_incidence) continue;
      double z = t * dir.dot(rot.col(2));  // depth along the optical axis
      if (z < noise.min_range || z > noise.max_range) continue;
      if (noise.sigma_at_1m > 0) z += noise.sigma_at_1m * z * z * gauss(rng);
      if (noise.quantization > 0) {
        const double step = noise.quantization * z * z;
        z = std::round(z / step) * step;
      }
      const Eigen::Vector3d world = eye + rot * (ray_cam * z);
      p.x = static_cast<float>(world.x());
      p.y = static_cast<float>(world.y());
      p.z = static_cast<float>(world.z());
      p.normal_x = static_cast<float>(n.x());
      p.normal_y = static_cast<float>(n.y());
      p.normal_z = static_cast<float>(n.z());
      view.triangle[i] = tri;
      view.depth[i] = static_cast<float>(z);
    }
  });
  return view;
}

}  // namespace dome::sim
