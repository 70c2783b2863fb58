// Embedding Dome's grasp detector: one Detector built at start-up, shared by
// two threads that each detect grasps (as a robot program might for two
// cameras). Reads a PCD/PLY file given on the command line, or renders a
// synthetic tabletop scene with Dome's simulated depth camera.
#include <dome/detect/detector.hpp>
#include <dome/detect/grasp_io.hpp>
#include <dome/engine/error.hpp>
#include <dome/sim/depth_camera.hpp>
#include <dome/sim/scene.hpp>
#include <iostream>
#include <thread>

int main(int argc, char** argv) {
  try {
    dome::detect::DetectorConfig config;  // GPD's defaults, antipodal classifier
    config.num_threads = 1;               // per call; the two calls run in parallel
    config.num_samples = 200;
    dome::detect::InputCloud input;
    if (argc > 1) {
      input = dome::detect::load_cloud(argv[1]);
    } else {
      const dome::sim::TabletopScene scene = dome::sim::make_tabletop_scene({});
      const dome::sim::RayCaster caster(scene.combined());
      input.cloud = caster.render(scene.camera).cloud;
      input.source = "synthetic tabletop";
      config.camera_positions = {scene.camera.position()};
      const Eigen::AlignedBox3d ws = scene.workspace();
      config.workspace = {
          {ws.min().x(), ws.max().x(), ws.min().y(), ws.max().y(), ws.min().z(), ws.max().z()}};
      config.workspace_grasps = config.workspace;
    }
    const dome::detect::Detector detector(config);  // weights (if any) load once, here

    dome::detect::Detection a, b;
    std::thread t1([&] { a = detector.detect(input); });
    std::thread t2([&] { b = detector.detect(input); });
    t1.join();
    t2.join();

    if (a.grasps.empty()) {
      std::cout << "no grasps found in " << input.source << "\n";
      return 0;
    }
    const dome::detect::Grasp& best = a.grasps.front();
    const Eigen::Vector3d p = best.position();  // hand base centre
    const Eigen::Quaterniond q = best.quaternion();
    std::cout << a.grasps.size() << " grasps in " << input.source << " (" << a.timings.total
              << " s); best: score " << best.score << ", position " << p.transpose()
              << ", quaternion wxyz " << q.w() << " " << q.coeffs().head<3>().transpose()
              << ", width " << best.width << "\n";
    // Both threads saw the same cloud with the same seed: same grasps.
    const bool same = a.grasps.size() == b.grasps.size() &&
                      a.grasps.front().position() == b.grasps.front().position();
    std::cout << "concurrent calls agree: " << (same ? "yes" : "NO") << "\n";
    dome::detect::write_json(a, "example_embed_grasps.json");
    return same ? 0 : 2;
  } catch (const dome::Error& e) {
    std::cerr << "example_embed: " << e.what() << "\n";
    return 1;
  }
}
