// Episode generation (paper, "Episode Settings"): random collision-free starts 0.5-2 m above
// the floor with random yaw, goal instances with a goal image in which the instance is wholly
// in frame and unoccluded, difficulty by Euclidean start-goal distance, balanced per
// difficulty, and L = the shortest collision-free path (0.1 m grid on the true geometry,
// inflated by the body radius, then shortened by line of sight) to the nearest success pose.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <optional>
#include <iostream>
#include <sstream>

#include "qnav/error.hpp"
#include "qnav/image_io.hpp"
#include "qnav/sim/category_table.hpp"
#include "qnav/sim/sim_environment.hpp"

namespace qnav::sim {

namespace {

// Whether all eight corners of `box` project inside the image in front of the camera.
bool wholly_in_frame(const Eigen::AlignedBox3d& box, const Pose& pose, const CameraModel& cam) {
  const Eigen::Matrix3d R = pose.orientation.toRotationMatrix();
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d corner = box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k));
    const Eigen::Vector3d b = R.transpose() * (corner - pose.position);  // body frame: x forward
    if (b.x() < 0.1) return false;
    const double u = cam.cx - cam.fx * b.y() / b.x(), v = cam.cy - cam.fy * b.z() / b.x();
    if (u < 0 || u > cam.width - 1 || v < 0 || v > cam.height - 1) return false;
  }
  return true;
}

int count(const InstanceImage& ids, int id) {
  int n = 0;
  for (int v : ids.data) n += v == id;
  return n;
}

struct GoalView {
  Pose pose;
  double coverage = 0;
};

}  // namespace

std::vector<Episode> SimEnvironment::generate_episodes(const DatasetRequest& req) {
  const std::vector<std::string> scenes = source_->split(req.split);
  if (scenes.empty()) throw Error("environment '" + source_->name() + "' has no scenes in split '" + req.split + "'");
  const int per = req.episodes_per_difficulty;
  std::vector<Episode> out[3];
  std::mt19937_64 rng(req.seed * 0x2545F4914F6CDD1Dull + std::hash<std::string>{}(req.split));
  std::filesystem::create_directories(req.output_dir / "goal_images");
  const CameraModel& cam = options_.camera;

  auto full = [&] { return static_cast<int>(out[0].size()) >= per && static_cast<int>(out[1].size()) >= per &&
                           static_cast<int>(out[2].size()) >= per; };
  // Round robin over scenes so every scene contributes; each pass takes at most one episode
  // per (scene, difficulty) and goal instances rotate.
  for (int pass = 0; pass < 12 && !full(); ++pass) {
    for (size_t si = 0; si < scenes.size() && !full(); ++si) {
      LoadedScene& ls = load(scenes[si]);
      current_ = &ls;
      const Scene& scene = *ls.scene;
      const TrueMap& map = ls.true_map(options_.true_map);
      const GridShape& g = map.grid();
      std::mt19937_64 srng(rng() ^ (si * 7919 + pass));
      std::vector<const SceneInstance*> goals;
      for (const auto& inst : scene.instances) {
        const CategoryRule* rule = rule_of(inst.object.category);
        if ((rule && !rule->goal) || inst.object.box.sizes().maxCoeff() < options_.goal_min_size) continue;
        goals.push_back(&inst);
      }
      std::shuffle(goals.begin(), goals.end(), srng);
      bool taken[3] = {false, false, false};
      for (const SceneInstance* goal : goals) {
        if (full() || (taken[0] && taken[1] && taken[2])) break;
        const ObjectInstance& obj = goal->object;
        // Goal image: a level camera 0.8-2.5 m from the instance looking at its centre.
        auto solo_mesh = instance_mesh(scene.mesh, obj.id);
        if (solo_mesh->triangles.empty()) continue;
        const Renderer solo(solo_mesh, {}, options_.render);
        std::uniform_real_distribution<double> ang(-M_PI, M_PI), dist(options_.goal_min_distance, options_.goal_max_distance);
        std::uniform_real_distribution<double> height(options_.start_min_height, options_.start_max_height);
        std::optional<GoalView> best;
        for (int k = 0; k < 40; ++k) {
          const double a = ang(srng), r = dist(srng);
          const Eigen::Vector3d c = obj.box.center();
          const Eigen::Vector3d p(c.x() + r * std::cos(a), c.y() + r * std::sin(a), scene.floor_z + height(srng));
          if (!map.free(g.cell_of(p))) continue;
          const Pose pose = Pose::from_position_yaw(p, std::atan2(c.y() - p.y(), c.x() - p.x()));
          if (!wholly_in_frame(obj.box, pose, cam)) continue;
          InstanceImage ids, solo_ids;
          ls.renderer->render(pose, cam, nullptr, nullptr, &ids);
          solo.render(pose, cam, nullptr, nullptr, &solo_ids);
          const int visible = count(ids, obj.id), unoccluded = count(solo_ids, obj.id);
          if (unoccluded == 0) continue;
          const double fraction = static_cast<double>(visible) / unoccluded;
          const double coverage = static_cast<double>(visible) / (cam.width * cam.height);
          if (fraction < options_.goal_min_visible_fraction || coverage < options_.goal_min_coverage) continue;
          best = GoalView{pose, coverage};
          break;  // the first valid view: random distance and direction, not always the closest
        }
        if (!best) continue;
        episode_.goal_object_id = obj.id;
        objects_ = scene.objects();
        goal_region_.reset();
        const GoalRegion& region = goal_region();
        if (region.cells.empty()) continue;

        // Starts: free voxels at 0.5-2 m, reachable, binned by Euclidean distance to the goal.
        for (int attempt = 0; attempt < 400; ++attempt) {
          std::uniform_int_distribution<int> ux(0, g.dims.x() - 1), uy(0, g.dims.y() - 1), uz(0, g.dims.z() - 1);
          const Eigen::Vector3i cell(ux(srng), uy(srng), uz(srng));
          const Eigen::Vector3d p = g.center(cell);
          const double h = p.z() - scene.floor_z;
          if (h < options_.start_min_height || h > options_.start_max_height || !map.free(cell)) continue;
          if (!std::isfinite(region.field[g.index(cell)])) continue;  // unreachable
          // L: the grid path shortened by line-of-sight (the oracle's path), a tighter estimate
          // of the true shortest path than the 26-connected grid length, which overestimates
          // by up to ~8%.
          const double L = polyline_length(truth_.optimal_path(p));
          if (L < 0.5) continue;  // already at the goal
          const double euclid = (p - obj.box.center()).norm();
          Difficulty d;
          if (!difficulty_of(euclid, d)) continue;
          const int di = static_cast<int>(d);
          if (taken[di] || static_cast<int>(out[di].size()) >= per) continue;
          Episode e;
          e.scene_id = scene.id;
          e.start = Pose::from_position_yaw(p, ang(srng));
          e.goal_object_id = obj.id;
          e.object_category = obj.category;
          e.geodesic_distance = L;
          e.euclidean_distance = euclid;
          e.difficulty = d;
          e.goal_camera_pose = best->pose;
          std::ostringstream id;
          id << req.split << "_" << to_string(d) << "_" << std::setw(3) << std::setfill('0') << out[di].size();
          e.episode_id = id.str();
          e.goal_image = "goal_images/" + e.episode_id + ".png";
          ImageRGB goal_rgb;
          ls.renderer->render(best->pose, cam, &goal_rgb, nullptr, nullptr);
          write_png(req.output_dir / e.goal_image, goal_rgb);
          out[di].push_back(e);
          taken[di] = true;
          break;  // one episode per goal instance, so goal images differ
        }
      }
      std::cerr << "dataset: scene " << scene.id << " pass " << pass + 1 << ": easy " << out[0].size() << ", medium "
                << out[1].size() << ", hard " << out[2].size() << " of " << per << "\n";
    }
  }
  current_ = nullptr;
  std::vector<Episode> all;
  for (auto& v : out) all.insert(all.end(), v.begin(), v.end());
  // Scene-major order: an evaluation loads each scene once.
  std::stable_sort(all.begin(), all.end(), [](const Episode& a, const Episode& b) { return a.scene_id < b.scene_id; });
  if (!full())
    std::cerr << "dataset: warning: could not fill every difficulty (easy " << out[0].size() << ", medium "
              << out[1].size() << ", hard " << out[2].size() << " of " << per << ")\n";
  return all;
}

}  // namespace qnav::sim
