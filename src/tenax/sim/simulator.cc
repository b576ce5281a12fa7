#include "tenax/sim/simulator.h"

#include <GL/osmesa.h>
#include <mujoco/mujoco.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "tenax/common/log.h"
#include "tenax/sim/textures.h"

namespace tenax {
namespace fs = std::filesystem;

namespace {

// MuJoCo reports through process-wide C function pointers with no user data, so the handlers
// and the warning count are necessarily process-wide too. Its default error handler waits on
// standard input and exits; ours logs and aborts (an mju_error is a broken invariant: model and
// inputs are validated before they reach MuJoCo).
std::atomic<int> g_mujoco_warnings{0};

void MujocoError(const char* msg) {
  std::fprintf(stderr, "tenax: MuJoCo error: %s\n", msg);
  std::abort();
}

void MujocoWarning(const char* msg) {
  ++g_mujoco_warnings;
  log::Warn("MuJoCo warning: {}", msg);
}

void InstallMujocoHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = MujocoError;
    mju_user_warning = MujocoWarning;
  });
}

// The robot tenax adds to every world: a TurtleBot 2-like differential-drive base. Frame B is
// the body frame: origin on the floor below the wheel axle, x forward, z up.
std::string RobotXml(const SimOptions& o) {
  const SimRobotOptions& r = o.robot;
  const SimCameraOptions& c = o.camera;
  const double pitch = c.pitch_deg * M_PI / 180.0;
  const double s = std::sin(pitch), co = std::cos(pitch);
  const double half_sep = r.wheel_separation_m / 2.0;
  const double caster = 0.015;
  std::ostringstream x;
  x.precision(9);
  x << "<worldbody>\n"
    << "<body name=\"tnx_base\" pos=\"0 0 0\">\n"
    << "  <freejoint name=\"tnx_free\"/>\n"
    << "  <geom name=\"tnx_chassis\" type=\"cylinder\" size=\"" << r.body_radius_m << " 0.045\" pos=\"0 0 0.085\""
    << " mass=\"" << r.mass_kg << "\" rgba=\"0.15 0.15 0.15 1\" friction=\"0.3 0.005 0.0001\"/>\n"
    << "  <geom name=\"tnx_mast\" type=\"box\" size=\"0.01 0.01 " << (c.height_m - 0.13) / 2 << "\" pos=\""
    << c.forward_m - 0.03 << " 0 " << (c.height_m + 0.13) / 2 << "\" contype=\"0\" conaffinity=\"0\" mass=\"0.05\""
    << " rgba=\"0.3 0.3 0.3 1\"/>\n"
    << "  <camera name=\"tnx_camera\" pos=\"" << c.forward_m << " 0 " << c.height_m << "\" xyaxes=\"0 -1 0 " << s
    << " 0 " << co << "\" fovy=\"" << c.fovy_deg << "\"/>\n"
    << "  <geom name=\"tnx_caster_front\" type=\"sphere\" size=\"" << caster << "\" pos=\"" << r.body_radius_m - 0.05
    << " 0 " << caster << "\" condim=\"1\" priority=\"1\" friction=\"0 0 0\" mass=\"0.02\"/>\n"
    << "  <geom name=\"tnx_caster_back\" type=\"sphere\" size=\"" << caster << "\" pos=\"" << -(r.body_radius_m - 0.05)
    << " 0 " << caster << "\" condim=\"1\" priority=\"1\" friction=\"0 0 0\" mass=\"0.02\"/>\n";
  for (const char* side : {"left", "right"}) {
    const double y = std::string(side) == "left" ? half_sep : -half_sep;
    x << "  <body name=\"tnx_wheel_" << side << "\" pos=\"0 " << y << " " << r.wheel_radius_m << "\">\n"
      << "    <joint name=\"tnx_wheel_" << side << "\" type=\"hinge\" axis=\"0 1 0\" damping=\"0.001\" armature=\"0.01\"/>\n"
      // A sphere rolls on the floor with one smooth contact (a cylinder's rim contacts chatter);
      // the cylinder is what the camera would see.
      << "    <geom name=\"tnx_wheel_" << side << "\" type=\"sphere\" size=\"" << r.wheel_radius_m
      << "\" mass=\"0.1\" friction=\"1.2 0.01 0.001\" group=\"3\" rgba=\"0.05 0.05 0.05 0\"/>\n"
      << "    <geom name=\"tnx_wheel_" << side << "_visual\" type=\"cylinder\" size=\"" << r.wheel_radius_m
      << " 0.01\" zaxis=\"0 1 0\" contype=\"0\" conaffinity=\"0\" mass=\"0.01\" rgba=\"0.05 0.05 0.05 1\"/>\n"
      << "  </body>\n";
  }
  x << "</body>\n</worldbody>\n<actuator>\n";
  for (const char* side : {"left", "right"}) {
    x << "  <velocity name=\"tnx_wheel_" << side << "\" joint=\"tnx_wheel_" << side << "\" kv=\"" << r.wheel_kv
      << "\" ctrllimited=\"true\" ctrlrange=\"" << -r.max_wheel_speed << " " << r.max_wheel_speed << "\"/>\n";
  }
  x << "</actuator>\n";
  return x.str();
}

std::string GeomName(const mjModel* m, int g) {
  const char* n = mj_id2name(m, mjOBJ_GEOM, g);
  return n ? std::string(n) : "geom " + std::to_string(g);
}

fs::path ExecutableDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

std::vector<fs::path> WorldDirs() {
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("TENAX_WORLDS_DIR")) dirs.emplace_back(env);
  const fs::path exe = ExecutableDir();
  if (!exe.empty()) dirs.push_back(exe / ".." / "share" / "tenax" / "worlds");
#ifdef TENAX_SOURCE_WORLDS_DIR
  dirs.emplace_back(TENAX_SOURCE_WORLDS_DIR);
#endif
  return dirs;
}

}  // namespace

std::vector<std::string> ShippedWorlds() {
  std::vector<std::string> names;
  for (const auto& dir : WorldDirs()) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      if (e.path().extension() == ".xml") names.push_back(e.path().stem().string());
    }
    if (!names.empty()) break;
  }
  std::sort(names.begin(), names.end());
  return names;
}

Result<fs::path> ResolveWorld(const std::string& name) {
  const fs::path as_path(name);
  if (name.find('/') != std::string::npos || as_path.extension() == ".xml") {
    if (!fs::exists(as_path)) return Error{name + ": world file does not exist"};
    return fs::absolute(as_path);
  }
  for (const auto& dir : WorldDirs()) {
    const fs::path p = dir / (name + ".xml");
    if (fs::exists(p)) return fs::canonical(p);
  }
  std::string known;
  for (const auto& w : ShippedWorlds()) known += (known.empty() ? "" : ", ") + w;
  return Error{"no shipped world named '" + name + "' (shipped: " + (known.empty() ? "none found" : known) +
               "); give a path to an MJCF file instead"};
}

struct Simulator::Impl {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  OSMesaContext gl = nullptr;
  std::vector<unsigned char> gl_buffer;
  int gl_width = 0, gl_height = 0;
  mjvScene scene;
  mjvCamera view;
  mjvOption vis_options;
  mjrContext context;
  bool context_made = false;
  bool scene_made = false;
  int camera_id = -1;
  int base_body = -1;
  int base_qpos = -1;
  int base_qvel = -1;
  int left_actuator = -1;
  int right_actuator = -1;
  std::vector<char> is_floor;  // per geom
  std::vector<char> is_robot;  // per geom
  // Lights as the world defined them, for the lighting presets.
  std::vector<mjtNum> light_pos0;
  std::vector<float> light_diffuse0, light_ambient0, light_specular0;
  float head_ambient0[3], head_diffuse0[3], head_specular0[3];
  std::vector<unsigned char> rgb;
  std::vector<unsigned char> seg;
  std::vector<float> depth;

  ~Impl() {
    // GL objects belong to this context: make it current before freeing them (another
    // simulator in the same thread may have made its own current since).
    if (gl && !gl_buffer.empty()) {
      OSMesaMakeCurrent(gl, gl_buffer.data(), GL_UNSIGNED_BYTE, gl_width, gl_height);
    }
    if (context_made) mjr_freeContext(&context);
    if (scene_made) mjv_freeScene(&scene);
    if (gl) OSMesaDestroyContext(gl);
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
};

Simulator::Simulator(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Simulator::~Simulator() = default;

Result<std::unique_ptr<Simulator>> Simulator::Create(const fs::path& world_file, const SimOptions& options) {
  InstallMujocoHandlers();
  std::string why;
  if (!options.Check(&why)) return Error{"simulator options: " + why};
  std::ifstream in(world_file);
  if (!in) return Error{world_file.string() + ": cannot open world file"};
  std::stringstream text;
  text << in.rdbuf();
  std::string xml = text.str();
  const auto close = xml.rfind("</mujoco>");
  if (close == std::string::npos) return Error{world_file.string() + ": not an MJCF file (no </mujoco>)"};
  if (xml.find("tnx_") != std::string::npos) {
    return Error{world_file.string() + ": names starting with 'tnx_' are reserved for the robot tenax adds"};
  }
  // Insert the robot as extra sections before </mujoco>. The robot's lines come last, so MuJoCo's
  // line numbers for the world's own errors stay those of the world file.
  xml.insert(close, RobotXml(options));

  // Load through a virtual file with the world's own path, so relative asset paths (meshes,
  // texture files, includes) resolve against the world's folder.
  const fs::path abs = fs::absolute(world_file);
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  const std::string vfs_name = abs.filename().string();
  if (mj_makeEmptyFileVFS(&vfs, vfs_name.c_str(), static_cast<int>(xml.size())) != 0) {
    return Error{world_file.string() + ": cannot stage the composed model"};
  }
  std::memcpy(vfs.filedata[vfs.nfile - 1], xml.data(), xml.size());
  char error[1024] = "";
  auto impl = std::make_unique<Impl>();
  impl->m = mj_loadXML(abs.c_str(), &vfs, error, sizeof(error));
  mj_deleteVFS(&vfs);
  if (!impl->m) return Error{world_file.string() + ": MuJoCo cannot load the world: " + error};
  mjModel* m = impl->m;
  m->opt.timestep = options.timestep_s;
  impl->d = mj_makeData(m);
  mjData* d = impl->d;

  impl->camera_id = mj_name2id(m, mjOBJ_CAMERA, "tnx_camera");
  impl->base_body = mj_name2id(m, mjOBJ_BODY, "tnx_base");
  const int free_joint = mj_name2id(m, mjOBJ_JOINT, "tnx_free");
  impl->base_qpos = m->jnt_qposadr[free_joint];
  impl->base_qvel = m->jnt_dofadr[free_joint];
  impl->left_actuator = mj_name2id(m, mjOBJ_ACTUATOR, "tnx_wheel_left");
  impl->right_actuator = mj_name2id(m, mjOBJ_ACTUATOR, "tnx_wheel_right");
  TENAX_CHECK(impl->camera_id >= 0 && impl->base_body >= 0 && impl->left_actuator >= 0, "robot model incomplete");

  auto sim = std::unique_ptr<Simulator>(new Simulator(std::move(impl)));
  Impl& I = *sim->impl_;
  sim->options_ = options;
  sim->world_.file = abs;

  // Floor and robot geoms.
  I.is_floor.assign(m->ngeom, 0);
  I.is_robot.assign(m->ngeom, 0);
  for (int g = 0; g < m->ngeom; ++g) {
    const char* name = mj_id2name(m, mjOBJ_GEOM, g);
    if (name && std::strncmp(name, "floor", 5) == 0) I.is_floor[g] = 1;
    int b = m->geom_bodyid[g];
    while (b > 0 && b != I.base_body) b = m->body_parentid[b];
    if (b == I.base_body) I.is_robot[g] = 1;
  }
  sim->world_.floor_geoms = static_cast<int>(std::count(I.is_floor.begin(), I.is_floor.end(), 1));
  if (sim->world_.floor_geoms == 0) {
    return Error{world_file.string() + ": the world has no ground: name at least one geom 'floor...'"};
  }

  // Spawn pose.
  const int spawn = mj_name2id(m, mjOBJ_SITE, "spawn");
  if (spawn >= 0) {
    const mjtNum* q = m->site_quat + 4 * spawn;
    sim->world_.spawn_x = m->site_pos[3 * spawn];
    sim->world_.spawn_y = m->site_pos[3 * spawn + 1];
    sim->world_.spawn_yaw = std::atan2(2.0 * (q[0] * q[3] + q[1] * q[2]), 1.0 - 2.0 * (q[2] * q[2] + q[3] * q[3]));
  }
  mj_resetData(m, d);
  sim->Teleport(sim->world_.spawn_x, sim->world_.spawn_y, sim->world_.spawn_yaw);

  // Floor extent and obstacle footprints (static geoms only: bodies welded to the world).
  bool have_floor_box = false;
  double fx0 = 1e9, fx1 = -1e9, fy0 = 1e9, fy1 = -1e9;
  for (int g = 0; g < m->ngeom; ++g) {
    if (I.is_robot[g]) continue;
    const mjtNum* p = d->geom_xpos + 3 * g;
    const mjtNum* R = d->geom_xmat + 9 * g;
    const mjtNum* size = m->geom_size + 3 * g;
    const int type = m->geom_type[g];
    if (I.is_floor[g]) {
      double hx = size[0], hy = size[1];
      if (type == mjGEOM_PLANE && (hx <= 0 || hy <= 0)) continue;  // an infinite plane bounds nothing
      have_floor_box = true;
      Footprint floor;
      floor.name = GeomName(m, g);
      floor.x = p[0];
      floor.y = p[1];
      floor.half_x = hx;
      floor.half_y = hy;
      floor.yaw = std::atan2(R[3], R[0]);
      sim->world_.floors.push_back(floor);
      fx0 = std::min(fx0, p[0] - hx);
      fx1 = std::max(fx1, p[0] + hx);
      fy0 = std::min(fy0, p[1] - hy);
      fy1 = std::max(fy1, p[1] + hy);
      continue;
    }
    if (m->body_weldid[m->geom_bodyid[g]] != 0) continue;  // moving bodies are not floor-plan obstacles
    if (m->geom_contype[g] == 0 && m->geom_conaffinity[g] == 0) continue;  // visual only
    Footprint f;
    f.name = GeomName(m, g);
    f.x = p[0];
    f.y = p[1];
    double half_z = 0;
    if (type == mjGEOM_BOX) {
      f.shape = Footprint::Shape::kBox;
      f.half_x = size[0];
      f.half_y = size[1];
      f.yaw = std::atan2(R[3], R[0]);
      half_z = std::abs(R[6] * size[0]) + std::abs(R[7] * size[1]) + std::abs(R[8] * size[2]);
    } else if (type == mjGEOM_CYLINDER || type == mjGEOM_CAPSULE || type == mjGEOM_SPHERE || type == mjGEOM_ELLIPSOID) {
      f.shape = Footprint::Shape::kCircle;
      f.radius = size[0];
      half_z = type == mjGEOM_SPHERE ? size[0] : size[1] + (type == mjGEOM_CAPSULE ? size[0] : 0);
    } else if (type == mjGEOM_PLANE) {
      continue;
    } else {
      f.shape = Footprint::Shape::kCircle;
      f.radius = m->geom_rbound[g];
      half_z = m->geom_rbound[g];
    }
    f.z_min = p[2] - half_z;
    f.z_max = p[2] + half_z;
    if (f.z_max < 0.02 || f.z_min > 0.5) continue;  // neither under the robot nor in its way
    sim->world_.obstacles.push_back(f);
  }
  if (!have_floor_box) {  // bound the floor by the obstacles instead
    for (const auto& o : sim->world_.obstacles) {
      const double r = o.shape == Footprint::Shape::kBox ? std::hypot(o.half_x, o.half_y) : o.radius;
      fx0 = std::min(fx0, o.x - r);
      fx1 = std::max(fx1, o.x + r);
      fy0 = std::min(fy0, o.y - r);
      fy1 = std::max(fy1, o.y + r);
    }
    if (fx0 > fx1) fx0 = -5, fx1 = 5, fy0 = -5, fy1 = 5;
  }
  sim->world_.floor_min_x = fx0;
  sim->world_.floor_max_x = fx1;
  sim->world_.floor_min_y = fy0;
  sim->world_.floor_max_y = fy1;

  // Generated textures, filled before the renderer uploads them.
  for (int t = 0; t < m->ntex; ++t) {
    const char* name = mj_id2name(m, mjOBJ_TEXTURE, t);
    if (!name) continue;
    const auto recipe = ParseTextureName(name);
    if (!recipe) continue;
    const cv::Mat rgb = GenerateTexture(*recipe, m->tex_width[t], m->tex_height[t]);
    std::memcpy(m->tex_rgb + m->tex_adr[t], rgb.data, static_cast<size_t>(m->tex_width[t]) * m->tex_height[t] * 3);
  }

  // Lights as defined, then the preset.
  I.light_pos0.assign(m->light_pos, m->light_pos + 3 * m->nlight);
  I.light_diffuse0.assign(m->light_diffuse, m->light_diffuse + 3 * m->nlight);
  I.light_ambient0.assign(m->light_ambient, m->light_ambient + 3 * m->nlight);
  I.light_specular0.assign(m->light_specular, m->light_specular + 3 * m->nlight);
  std::memcpy(I.head_ambient0, m->vis.headlight.ambient, sizeof(I.head_ambient0));
  std::memcpy(I.head_diffuse0, m->vis.headlight.diffuse, sizeof(I.head_diffuse0));
  std::memcpy(I.head_specular0, m->vis.headlight.specular, sizeof(I.head_specular0));
  if (Status s = sim->SetLighting(options.lighting); !s) return s.error();

  // Offscreen OpenGL through OSMesa (no display needed), then MuJoCo's renderer on an FBO.
  const int w = options.camera.width, h = options.camera.height;
  I.gl = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
  if (!I.gl) return Error{"OSMesa: cannot create an offscreen OpenGL context"};
  I.gl_buffer.resize(static_cast<size_t>(w) * h * 4);
  I.gl_width = w;
  I.gl_height = h;
  if (!OSMesaMakeCurrent(I.gl, I.gl_buffer.data(), GL_UNSIGNED_BYTE, w, h)) {
    return Error{"OSMesa: cannot make the offscreen context current"};
  }
  m->vis.global.offwidth = std::max(m->vis.global.offwidth, w);
  m->vis.global.offheight = std::max(m->vis.global.offheight, h);
  m->vis.quality.offsamples = 0;  // segmentation ids are exact only without multisampling
  if (options.camera.shadow_size > 0) m->vis.quality.shadowsize = options.camera.shadow_size;
  m->vis.map.znear = static_cast<float>(0.01 / std::max(m->stat.extent, 1e-3));  // 1 cm near plane
  mjv_defaultScene(&I.scene);
  mjv_makeScene(m, &I.scene, 2000);
  I.scene_made = true;
  mjv_defaultOption(&I.vis_options);
  // Sites (the spawn marker, say) are annotations, not scenery: a camera must not see them.
  for (int g = 0; g < mjNGROUP; ++g) I.vis_options.sitegroup[g] = 0;
  mjv_defaultCamera(&I.view);
  I.view.type = mjCAMERA_FIXED;
  I.view.fixedcamid = I.camera_id;
  mjr_defaultContext(&I.context);
  mjr_makeContext(m, &I.context, mjFONTSCALE_100);
  I.context_made = true;
  mjr_setBuffer(mjFB_OFFSCREEN, &I.context);
  if (I.context.currentBuffer != mjFB_OFFSCREEN) return Error{"MuJoCo: the offscreen framebuffer is not available"};
  I.rgb.resize(static_cast<size_t>(w) * h * 3);
  I.seg.resize(static_cast<size_t>(w) * h * 3);
  I.depth.resize(static_cast<size_t>(w) * h);

  sim->camera_ = PinholeCamera::FromFovY(w, h, options.camera.fovy_deg * M_PI / 180.0);
  sim->next_frame_t_ = 0.0;
  return sim;
}

Status Simulator::SetLighting(const std::string& preset) {
  mjModel* m = impl_->m;
  Impl& I = *impl_;
  if (preset != "day" && preset != "night") return Error{"lighting must be 'day' or 'night', got '" + preset + "'"};
  const bool night = preset == "night";
  const double width = world_.floor_max_x - world_.floor_min_x, depth = world_.floor_max_y - world_.floor_min_y;
  for (int l = 0; l < m->nlight; ++l) {
    for (int k = 0; k < 3; ++k) {
      m->light_diffuse[3 * l + k] = I.light_diffuse0[3 * l + k] * (night ? 0.35f : 1.0f);
      m->light_ambient[3 * l + k] = I.light_ambient0[3 * l + k] * (night ? 0.15f : 1.0f);
      m->light_specular[3 * l + k] = I.light_specular0[3 * l + k] * (night ? 0.1f : 1.0f);
    }
    // At night the lights move off-centre (alternately), so the room is unevenly lit.
    const double shift = night ? (l % 2 ? -0.3 : 0.3) : 0.0;
    m->light_pos[3 * l] = I.light_pos0[3 * l] + shift * width;
    m->light_pos[3 * l + 1] = I.light_pos0[3 * l + 1] - shift * depth * 0.8;
  }
  const bool no_lights = m->nlight == 0;
  for (int k = 0; k < 3; ++k) {
    if (night) {
      m->vis.headlight.ambient[k] = 0.03f;
      m->vis.headlight.diffuse[k] = no_lights ? 0.15f : 0.08f;
      m->vis.headlight.specular[k] = 0.0f;
    } else {
      m->vis.headlight.ambient[k] = I.head_ambient0[k];
      m->vis.headlight.diffuse[k] = I.head_diffuse0[k];
      m->vis.headlight.specular[k] = I.head_specular0[k];
    }
  }
  options_.lighting = preset;
  mj_forward(m, impl_->d);
  return Status::Ok();
}

void Simulator::Teleport(double x, double y, double yaw) {
  mjModel* m = impl_->m;
  mjData* d = impl_->d;
  mjtNum* q = d->qpos + impl_->base_qpos;
  q[0] = x;
  q[1] = y;
  q[2] = 0.0;
  q[3] = std::cos(yaw / 2);
  q[4] = 0;
  q[5] = 0;
  q[6] = std::sin(yaw / 2);
  for (int i = 0; i < 6; ++i) d->qvel[impl_->base_qvel + i] = 0;
  mj_forward(m, d);
}

void Simulator::SetCommand(double v, double omega) {
  const auto& r = options_.robot;
  double left = (v - omega * r.wheel_separation_m / 2) / r.wheel_radius_m;
  double right = (v + omega * r.wheel_separation_m / 2) / r.wheel_radius_m;
  // Keep the ratio (the path's curvature) when a wheel would exceed its top speed.
  const double peak = std::max(std::abs(left), std::abs(right));
  if (peak > r.max_wheel_speed) {
    left *= r.max_wheel_speed / peak;
    right *= r.max_wheel_speed / peak;
  }
  impl_->d->ctrl[impl_->left_actuator] = left;
  impl_->d->ctrl[impl_->right_actuator] = right;
}

void Simulator::PhysicsStep() {
  // mj_step1 -> controls (already in d->ctrl) -> mj_step2, as STYLE.md asks.
  mj_step1(impl_->m, impl_->d);
  mj_step2(impl_->m, impl_->d);
  UpdateContacts();
}

void Simulator::UpdateContacts() {
  const mjModel* m = impl_->m;
  const mjData* d = impl_->d;
  int obstacle = -1;
  for (int i = 0; i < d->ncon && obstacle < 0; ++i) {
    const mjContact& c = d->contact[i];
    if (c.dist > 0) continue;
    const bool r1 = impl_->is_robot[c.geom1], r2 = impl_->is_robot[c.geom2];
    if (r1 == r2) continue;
    const int other = r1 ? c.geom2 : c.geom1;
    if (impl_->is_floor[other]) continue;
    obstacle = other;
  }
  const double t = d->time;
  if (obstacle >= 0) {
    if (!touching_ && t - last_touch_t_ > options_.collision_debounce_s) {
      const mjtNum* p = d->xpos + 3 * impl_->base_body;
      collisions_.push_back({t, p[0], p[1], GeomName(m, obstacle)});
    }
    touching_ = true;
    last_touch_t_ = t;
  } else {
    touching_ = false;
  }
}

void Simulator::StepTo(double t) {
  while (impl_->d->time + 0.5 * impl_->m->opt.timestep < t) PhysicsStep();
}

SimFrame Simulator::StepFrame() {
  if (frame_index_ > 0) StepTo(next_frame_t_);
  SimFrame f = Render();
  next_frame_t_ = (frame_index_ + 1) / options_.camera.fps;
  ++frame_index_;
  return f;
}

SimFrame Simulator::Render() {
  Impl& I = *impl_;
  mjModel* m = I.m;
  mjData* d = I.d;
  const int w = options_.camera.width, h = options_.camera.height;
  OSMesaMakeCurrent(I.gl, I.gl_buffer.data(), GL_UNSIGNED_BYTE, w, h);
  const mjrRect viewport = {0, 0, w, h};
  mjv_updateScene(m, d, &I.vis_options, nullptr, &I.view, mjCAT_ALL, &I.scene);
  const bool mask = options_.camera.render_mask, depth = options_.camera.render_depth;
  I.scene.flags[mjRND_SEGMENT] = 0;
  I.scene.flags[mjRND_IDCOLOR] = 0;
  mjr_render(viewport, &I.scene, &I.context);
  mjr_readPixels(I.rgb.data(), depth && !mask ? I.depth.data() : nullptr, viewport, &I.context);

  SimFrame f;
  f.index = frame_index_;
  f.t = d->time;
  cv::Mat rgb_up(h, w, CV_8UC3, I.rgb.data());
  cv::Mat rgb;
  cv::flip(rgb_up, rgb, 0);  // OpenGL rows run bottom-up
  cv::cvtColor(rgb, f.bgr, cv::COLOR_RGB2BGR);

  if (mask) {
    I.scene.flags[mjRND_SEGMENT] = 1;
    I.scene.flags[mjRND_IDCOLOR] = 1;
    mjr_render(viewport, &I.scene, &I.context);
    mjr_readPixels(I.seg.data(), depth ? I.depth.data() : nullptr, viewport, &I.context);
    I.scene.flags[mjRND_SEGMENT] = 0;
    I.scene.flags[mjRND_IDCOLOR] = 0;
    // Each pixel holds segid + 1 of the scene geom it shows; map scene geoms to model geoms.
    std::vector<char> seg_is_floor(I.scene.ngeom + 1, 0);
    for (int i = 0; i < I.scene.ngeom; ++i) {
      const mjvGeom& g = I.scene.geoms[i];
      if (g.segid >= 0 && g.segid < I.scene.ngeom && g.objtype == mjOBJ_GEOM && g.objid >= 0 && I.is_floor[g.objid]) {
        seg_is_floor[g.segid] = 1;
      }
    }
    f.ground_mask.create(h, w, CV_8UC1);
    for (int y = 0; y < h; ++y) {
      const unsigned char* row = I.seg.data() + static_cast<size_t>(h - 1 - y) * w * 3;
      uint8_t* out = f.ground_mask.ptr<uint8_t>(y);
      for (int x = 0; x < w; ++x) {
        const int id = row[3 * x] + (row[3 * x + 1] << 8) + (row[3 * x + 2] << 16) - 1;
        out[x] = (id >= 0 && id < I.scene.ngeom && seg_is_floor[id]) ? 255 : 0;
      }
    }
  }
  if (depth) {
    // OpenGL's depth buffer is non-linear in [0, 1]; convert to metres along the optical axis.
    const double extent = m->stat.extent;
    const double znear = m->vis.map.znear * extent, zfar = m->vis.map.zfar * extent;
    f.depth_m.create(h, w, CV_32F);
    for (int y = 0; y < h; ++y) {
      const float* row = I.depth.data() + static_cast<size_t>(h - 1 - y) * w;
      float* out = f.depth_m.ptr<float>(y);
      for (int x = 0; x < w; ++x) {
        const double z = row[x];
        out[x] = z >= 1.0 ? 0.0f : static_cast<float>(znear / (1.0 - z * (1.0 - znear / zfar)));
      }
    }
  }
  f.T_W_C = T_W_C();
  f.T_W_B = T_W_B();
  return f;
}

double Simulator::time() const { return impl_->d->time; }

SE3 Simulator::T_W_B() const {
  const mjData* d = impl_->d;
  const mjtNum* p = d->xpos + 3 * impl_->base_body;
  const mjtNum* q = d->xquat + 4 * impl_->base_body;
  return SE3(Eigen::Quaterniond(q[0], q[1], q[2], q[3]), Eigen::Vector3d(p[0], p[1], p[2]));
}

SE3 Simulator::T_W_C() const {
  const mjData* d = impl_->d;
  const mjtNum* p = d->cam_xpos + 3 * impl_->camera_id;
  const mjtNum* R = d->cam_xmat + 9 * impl_->camera_id;
  Eigen::Matrix3d R_W_Cmj;
  R_W_Cmj << R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8];
  // MuJoCo's camera looks along -z with y up; OpenCV's along +z with y down.
  const Eigen::Matrix3d R_W_C = R_W_Cmj * Eigen::Vector3d(1, -1, -1).asDiagonal();
  return SE3(R_W_C, Eigen::Vector3d(p[0], p[1], p[2]));
}

Eigen::Vector2d Simulator::BaseVelocity() const {
  const mjtNum* v = impl_->d->qvel + impl_->base_qvel;  // free joint: linear (world), angular (local)
  const SE3 T = T_W_B();
  const Eigen::Vector3d v_B = T.rotation().conjugate() * Eigen::Vector3d(v[0], v[1], v[2]);
  return {v_B.x(), v[5]};
}

double Simulator::RayDistance(double bearing, double max_range) const {
  const SE3 T = T_W_B();
  const Eigen::Vector3d dir_B(std::cos(bearing), std::sin(bearing), 0.0);
  const Eigen::Vector3d dir = T.rotation() * dir_B;
  const mjtNum pnt[3] = {T.translation().x(), T.translation().y(), T.translation().z() + 0.1};
  const mjtNum vec[3] = {dir.x(), dir.y(), 0.0};
  int geom = -1;
  const mjtNum dist = mj_ray(impl_->m, impl_->d, pnt, vec, nullptr, 1, impl_->base_body, &geom);
  if (dist < 0 || dist > max_range) return max_range;
  return dist;
}

int Simulator::warnings() const { return g_mujoco_warnings.load(); }

}  // namespace tenax
