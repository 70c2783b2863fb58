#include "dome/detect/grasp_io.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "dome/engine/error.hpp"

namespace dome::detect {

namespace {

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

Eigen::Vector3d get_vec(const nlohmann::json& j, const char* key) {
  if (!j.contains(key) || !j[key].is_array() || j[key].size() != 3)
    throw Error(std::string("grasp JSON: '") + key + "' must be an array of 3 numbers");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!j[key][static_cast<size_t>(i)].is_number())
      throw Error(std::string("grasp JSON: '") + key + "' must be an array of 3 numbers");
    v[i] = j[key][static_cast<size_t>(i)].get<double>();
  }
  return v;
}

double get_num(const nlohmann::json& j, const char* key) {
  if (!j.contains(key) || !j[key].is_number())
    throw Error(std::string("grasp JSON: '") + key + "' must be a number");
  return j[key].get<double>();
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  if (!f) throw Error("cannot write '" + path + "'");
  f << text;
  if (!f) throw Error("error writing '" + path + "'");
}

}  // namespace

nlohmann::json grasp_to_json(const Grasp& g) {
  const Eigen::Quaterniond q = g.quaternion();
  return {{"position", vec(g.position())},
          {"center", vec(g.center())},
          {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}},
          {"approach", vec(g.hand.approach())},
          {"binormal", vec(g.hand.binormal())},
          {"axis", vec(g.hand.axis())},
          {"width", g.width},
          {"score", g.score},
          {"raw_score", g.raw_score},
          {"sample", vec(g.hand.sample)},
          {"sample_index", g.sample_index},
          {"orientation_index", g.orientation_index},
          {"finger_placement", g.finger_placement},
          {"closing_region",
           {{"bottom", g.hand.bottom}, {"top", g.hand.top}, {"lateral_center", g.hand.center}}},
          {"antipodal", {{"left_viable", g.left_viable}, {"right_viable", g.right_viable}}},
          {"pipeline", g.pipeline},
          {"weights", g.weights}};
}

Grasp grasp_from_json(const nlohmann::json& j) {
  if (!j.is_object()) throw Error("grasp JSON: each grasp must be an object");
  Grasp g;
  g.hand.sample = get_vec(j, "sample");
  g.hand.rotation.col(0) = get_vec(j, "approach");
  g.hand.rotation.col(1) = get_vec(j, "binormal");
  g.hand.rotation.col(2) = get_vec(j, "axis");
  if (!j.contains("closing_region") || !j["closing_region"].is_object())
    throw Error("grasp JSON: 'closing_region' must be an object");
  const auto& cr = j["closing_region"];
  g.hand.bottom = get_num(cr, "bottom");
  g.hand.top = get_num(cr, "top");
  g.hand.center = get_num(cr, "lateral_center");
  g.hand.validate(1e-3);
  g.width = get_num(j, "width");
  g.score = get_num(j, "score");
  g.raw_score = get_num(j, "raw_score");
  g.sample_index = j.value("sample_index", -1);
  g.orientation_index = j.value("orientation_index", -1);
  g.finger_placement = j.value("finger_placement", -1);
  if (j.contains("antipodal") && j["antipodal"].is_object()) {
    g.left_viable = j["antipodal"].value("left_viable", 0);
    g.right_viable = j["antipodal"].value("right_viable", 0);
  }
  g.pipeline = j.value("pipeline", "");
  g.weights = j.value("weights", "");
  // The position is derived; a file whose position disagrees was edited inconsistently.
  if ((get_vec(j, "position") - g.position()).norm() > 1e-6)
    throw Error("grasp JSON: 'position' disagrees with sample, rotation and closing_region");
  return g;
}

nlohmann::json detection_to_json(const Detection& d) {
  nlohmann::json grasps = nlohmann::json::array();
  for (const auto& g : d.grasps) grasps.push_back(grasp_to_json(g));
  nlohmann::json t = nlohmann::json::object();
  for (const auto& [name, s] : d.timings.stages) t[name] = s;
  t["total"] = d.timings.total;
  return {{"grasps", grasps}, {"timings_s", t}, {"metadata", d.metadata}};
}

Detection detection_from_json(const nlohmann::json& j) {
  if (!j.is_object() || !j.contains("grasps") || !j["grasps"].is_array())
    throw Error("detection JSON: expected an object with a 'grasps' array");
  Detection d;
  for (const auto& g : j["grasps"]) d.grasps.push_back(grasp_from_json(g));
  if (j.contains("timings_s") && j["timings_s"].is_object())
    for (const auto& [name, s] : j["timings_s"].items()) {
      if (!s.is_number()) throw Error("detection JSON: timings_s." + name + " must be a number");
      if (name == "total")
        d.timings.total = s.get<double>();
      else
        d.timings.stages.emplace_back(name, s.get<double>());
    }
  if (j.contains("metadata")) d.metadata = j["metadata"];
  return d;
}

void write_json(const Detection& d, const std::string& path) {
  write_file(path, detection_to_json(d).dump(2) + "\n");
}

Detection read_json(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw Error("cannot open '" + path + "'");
  nlohmann::json j;
  try {
    f >> j;
  } catch (const nlohmann::json::exception& e) {
    throw Error("'" + path + "' is not valid JSON: " + e.what());
  }
  try {
    return detection_from_json(j);
  } catch (const Error& e) {
    throw Error("'" + path + "': " + e.what());
  }
}

std::string detection_to_csv(const Detection& d) {
  std::ostringstream os;
  os << std::setprecision(9);
  os << "rank,score,raw_score,width,px,py,pz,qw,qx,qy,qz,ax,ay,az,bx,by,bz,hx,hy,hz,cx,cy,cz,sx,sy,"
        "sz,pipeline,"
        "weights\n";
  int rank = 0;
  for (const auto& g : d.grasps) {
    const Eigen::Quaterniond q = g.quaternion();
    const Eigen::Vector3d p = g.position(), a = g.hand.approach(), b = g.hand.binormal(),
                          h = g.hand.axis(), c = g.center(), s = g.hand.sample;
    os << rank++ << ',' << g.score << ',' << g.raw_score << ',' << g.width;
    for (const Eigen::Vector3d* v : {&p}) os << ',' << v->x() << ',' << v->y() << ',' << v->z();
    os << ',' << q.w() << ',' << q.x() << ',' << q.y() << ',' << q.z();
    for (const Eigen::Vector3d* v : {&a, &b, &h, &c, &s})
      os << ',' << v->x() << ',' << v->y() << ',' << v->z();
    // Weights names are file paths: quote them for CSV (doubling quotes).
    std::string w;
    for (char ch : g.weights) w += ch == '"' ? std::string("\"\"") : std::string(1, ch);
    os << ',' << g.pipeline << ",\"" << w << "\"\n";
  }
  return os.str();
}

void write_csv(const Detection& d, const std::string& path) {
  write_file(path, detection_to_csv(d));
}

}  // namespace dome::detect
