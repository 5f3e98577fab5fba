#pragma once
// A built indoor scene: one triangle mesh (structure + furniture) and its object instances.
#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

#include "qnav/ground_truth.hpp"
#include "qnav/sim/mesh.hpp"

namespace qnav::sim {

struct Room {
  std::string type;              // room type name, e.g. "kitchen"
  Eigen::AlignedBox2d footprint; // inner footprint (inside the walls), metres
};

struct Doorway {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  bool along_x = true;   // the wall it cuts runs along x (the door is crossed along y)
  double width = 0.9, height = 2.1;
  int room_a = -1, room_b = -1;
};

struct SceneInstance {
  ObjectInstance object;  // id, category, model, 3D box
  std::string name;       // catalog name, e.g. "Oak chair"
  int room = -1;
};

struct Scene {
  std::string id;
  TriMesh mesh;  // triangle_instance holds SceneInstance ids (-1 for walls, floor, ceiling)
  std::vector<SceneInstance> instances;
  std::vector<Room> rooms;          // empty for loaded scans
  std::vector<Doorway> doorways;    // empty for loaded scans
  std::vector<Eigen::Vector3f> lights;  // point lights for the renderer (room centres below the ceiling)
  double floor_z = 0.0;
  double ceiling_height = 2.7;
  Eigen::AlignedBox3d bounds() const;
  std::vector<ObjectInstance> objects() const;
};

// Saves `scene` as DIR/<id>.glb (one glTF mesh per instance, named "instance_<id>", plus the
// structure) and DIR/<id>.json (instances with id, category, model, name and box).
void save_scene(const Scene& scene, const std::filesystem::path& dir);
// Loads any mesh assimp reads (GLB, glTF, OBJ, PLY, ...) with its instance list (JSON as
// written by save_scene). Meshes named "instance_<id>" carry that instance id; all others are
// structure. Throws Error naming the file for an unreadable or corrupt mesh or JSON.
Scene load_scene(const std::filesystem::path& mesh_file, const std::filesystem::path& instances_json);

}  // namespace qnav::sim
