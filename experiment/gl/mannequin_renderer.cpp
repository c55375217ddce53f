#include "experiment/gl/mannequin_renderer.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <numbers>

#include "experiment/gl/gl_util.h"
#include "experiment/mannequin_model.h"
#include "stimuli/mannequin.h"

namespace plm {

namespace {

using namespace mannequin_joint;
constexpr int kFloats = kInstanceFloats;

// Shared vertex layout: position (0), normal (1); instance attributes 2..6.
// Answers the index count.
int upload_mesh(unsigned& vao, unsigned& vbo, unsigned& ebo, unsigned& inst, const UnitMesh& mesh, int max_instances) {
  const std::vector<float>& v = mesh.vertices;
  const std::vector<unsigned>& idx = mesh.indices;
  glGenVertexArrays(1, &vao);
  glBindVertexArray(vao);
  glGenBuffers(1, &vbo);
  glBindBuffer(GL_ARRAY_BUFFER, vbo);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(v.size() * sizeof(float)), v.data(), GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), reinterpret_cast<void*>(3 * sizeof(float)));
  glGenBuffers(1, &ebo);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(idx.size() * sizeof(unsigned)), idx.data(), GL_STATIC_DRAW);
  glGenBuffers(1, &inst);
  glBindBuffer(GL_ARRAY_BUFFER, inst);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(max_instances * kFloats * sizeof(float)), nullptr, GL_STREAM_DRAW);
  for (int a = 0; a < 5; ++a) {
    glEnableVertexAttribArray(2 + a);
    glVertexAttribPointer(2 + a, 4, GL_FLOAT, GL_FALSE, kFloats * sizeof(float),
                          reinterpret_cast<void*>(a * 4 * sizeof(float)));
    glVertexAttribDivisor(2 + a, 1);
  }
  glBindVertexArray(0);
  return int(idx.size());
}

// Column-major 4x4 float matrices for the shaders.
using Mat4 = Eigen::Matrix4f;

Mat4 look_at(const Eigen::Vector3f& eye, const Eigen::Vector3f& target, const Eigen::Vector3f& up) {
  const Eigen::Vector3f f = (target - eye).normalized();
  const Eigen::Vector3f s = f.cross(up).normalized();
  const Eigen::Vector3f u = s.cross(f);
  Mat4 m = Mat4::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

// Focal length t = 1 / tan(fov_y / 2): y_ndc = t · y_view / -z_view.
Mat4 perspective_focal(float t, float aspect, float near_m, float far_m) {
  Mat4 m = Mat4::Zero();
  m(0, 0) = t / aspect;
  m(1, 1) = t;
  m(2, 2) = (far_m + near_m) / (near_m - far_m);
  m(2, 3) = 2 * far_m * near_m / (near_m - far_m);
  m(3, 2) = -1;
  return m;
}

Mat4 perspective(float fov_y_rad, float aspect, float near_m, float far_m) {
  return perspective_focal(1.0f / std::tan(fov_y_rad / 2), aspect, near_m, far_m);
}

Mat4 camera_view(const ViewCamera& cam) {
  const float yaw = float(cam.yaw_deg * std::numbers::pi / 180.0);
  const Eigen::Vector3f eye(float(cam.distance_m) * std::sin(yaw), float(cam.height_m),
                            float(cam.distance_m) * std::cos(yaw));
  const Eigen::Vector3f target(0, float(cam.target_height_m), 0);
  return look_at(eye, target, Eigen::Vector3f::UnitY());
}

}  // namespace

PixelRect quadrant_rect(int position, int fb_w, int fb_h) {
  const int half_w = fb_w / 2, half_h = fb_h / 2;
  const int col = position % 2, row = position / 2;  // row 0 = top
  PixelRect r;
  r.x = col * half_w;
  r.w = col == 0 ? half_w : fb_w - half_w;
  r.y = row == 0 ? half_h : 0;
  r.h = row == 0 ? fb_h - half_h : half_h;
  return r;
}

int quadrant_at(double x, double y, int win_w, int win_h) {
  if (x < 0 || y < 0 || x >= win_w || y >= win_h) return -1;
  const int col = x < win_w / 2.0 ? 0 : 1;
  const int row = y < win_h / 2.0 ? 0 : 1;
  return row * 2 + col;
}

std::array<double, 2> quadrant_centre(int position, int win_w, int win_h) {
  const int col = position % 2, row = position / 2;
  return {win_w * (0.25 + 0.5 * col), win_h * (0.25 + 0.5 * row)};
}

MannequinRenderer::~MannequinRenderer() { release(); }

void MannequinRenderer::release() {
  for (Mesh* m : {&sphere_, &ball_, &cylinder_, &quad_}) {
    if (m->vao) glDeleteVertexArrays(1, &m->vao);
    if (m->vbo) glDeleteBuffers(1, &m->vbo);
    if (m->ebo) glDeleteBuffers(1, &m->ebo);
    if (m->instances) glDeleteBuffers(1, &m->instances);
    *m = Mesh{};
  }
  if (body_program_) glDeleteProgram(body_program_);
  if (floor_program_) glDeleteProgram(floor_program_);
  body_program_ = floor_program_ = 0;
}

Status MannequinRenderer::init() {
  const MannequinShaders shaders = mannequin_shaders();
  auto body = link_program(shaders.body_vertex, shaders.body_fragment, "mannequin body");
  if (!body) return body.error();
  body_program_ = *body;
  auto floor = link_program(shaders.floor_vertex, shaders.floor_fragment, "mannequin floor");
  if (!floor) return floor.error();
  floor_program_ = *floor;
  u_view_proj_ = glGetUniformLocation(body_program_, "u_view_proj");
  u_view_ = glGetUniformLocation(body_program_, "u_view");
  u_key_ = glGetUniformLocation(body_program_, "u_key");
  u_fill_ = glGetUniformLocation(body_program_, "u_fill");
  u_up_ = glGetUniformLocation(body_program_, "u_up");
  u_wood_light_ = glGetUniformLocation(body_program_, "u_wood_light");
  u_wood_dark_ = glGetUniformLocation(body_program_, "u_wood_dark");
  u_floor_view_proj_ = glGetUniformLocation(floor_program_, "u_view_proj");
  u_half_ = glGetUniformLocation(body_program_, "u_half");
  // Light colours are fixed: warm key, cool weak fill, sky/ground ambient.
  const MannequinLight light;
  glUseProgram(body_program_);
  glUniform3fv(glGetUniformLocation(body_program_, "u_key_colour"), 1, light.key_colour.data());
  glUniform3fv(glGetUniformLocation(body_program_, "u_fill_colour"), 1, light.fill_colour.data());
  glUniform3fv(glGetUniformLocation(body_program_, "u_sky"), 1, light.sky.data());
  glUniform3fv(glGetUniformLocation(body_program_, "u_ground"), 1, light.ground.data());
  glUseProgram(0);

  const MannequinMeshes& meshes = mannequin_meshes();
  const int blobs = int(mannequin_blobs().size()), segments = int(mannequin_segments().size());
  auto upload = [](Mesh& m, const UnitMesh& unit, int max_instances) {
    m.index_count = upload_mesh(m.vao, m.vbo, m.ebo, m.instances, unit, max_instances);
  };
  upload(sphere_, meshes.sphere, kMannequinBigBlobs);
  upload(ball_, meshes.ball, blobs - kMannequinBigBlobs);
  upload(cylinder_, meshes.cylinder, segments);
  upload(quad_, meshes.quad, kMannequinFloorParts);
  compute_standing_points();
  if (GLenum e = glGetError(); e != GL_NO_ERROR)
    return InputError{"opengl", "", "error " + std::to_string(e) + " while creating the mannequin meshes"};
  return Ok{};
}

void MannequinRenderer::compute_standing_points() {
  // The rest pose standing on the floor: pelvis at its rest height above the origin.
  const Skeleton& skeleton = mannequin_skeleton();
  Pose rest;
  rest.root_translation = Vec3(0, mannequin_pelvis_height(), 0);
  rest.local_rotations.assign(skeleton.joint_count(), Quat::Identity());
  build_instances(forward_kinematics(skeleton, rest));
  standing_points_.clear();
  // Each vertex placed as the body shader places it (scale, taper, rotation, translation).
  auto add = [&](const std::vector<float>& mesh, const std::vector<float>& data, int count) {
    for (int i = 0; i < count; ++i) {
      const float* o = &data[size_t(i) * kFloats];
      Eigen::Matrix3d R;
      for (int c = 0; c < 3; ++c) R.col(c) = Vec3(o[4 * c], o[4 * c + 1], o[4 * c + 2]);
      const Vec3 t(o[3], o[7], o[11]);
      for (size_t k = 0; k + 5 < mesh.size(); k += 6) {
        const double taper = 1.0 + (o[15] - 1.0) * mesh[k + 1];
        const Vec3 local(mesh[k] * o[12] * taper, mesh[k + 1] * o[13], mesh[k + 2] * o[14] * taper);
        standing_points_.push_back(R * local + t);
      }
    }
  };
  const MannequinMeshes& meshes = mannequin_meshes();
  add(meshes.sphere.vertices, instances_.sphere, instances_.sphere_count);
  add(meshes.ball.vertices, instances_.ball, instances_.ball_count);
  add(meshes.cylinder.vertices, instances_.cylinder, instances_.cylinder_count);
}

std::array<double, 2> MannequinRenderer::standing_extent(const Mat4& view) const {
  double lo = 1e300, hi = -1e300;
  for (const Vec3& p : standing_points_) {
    const Eigen::Vector4f v = view * Eigen::Vector4f(float(p.x()), float(p.y()), float(p.z()), 1.0f);
    if (v.z() >= 0) continue;  // behind the eye
    const double t = double(v.y()) / double(-v.z());
    lo = std::min(lo, t), hi = std::max(hi, t);
  }
  if (lo > hi) return {0, 0};
  return {lo, hi};
}

double MannequinRenderer::standing_height_px(const PixelRect& vp, const ViewCamera& cam) const {
  if (cam.figure_height_px > 0) return cam.figure_height_px;
  const auto e = standing_extent(camera_view(cam));
  const double focal = 1.0 / std::tan(cam.fov_deg * std::numbers::pi / 180.0 / 2);
  return focal * (e[1] - e[0]) * vp.h / 2.0;
}

void MannequinRenderer::build_instances(const GlobalPose& pose) {
  build_mannequin_instances(pose, floor_colour_, instances_);
}

void MannequinRenderer::draw_mesh(const Mesh& mesh, const std::vector<float>& data, int count) {
  glBindVertexArray(mesh.vao);
  glBindBuffer(GL_ARRAY_BUFFER, mesh.instances);
  // Re-specifying (orphaning) the store lets a software rasteriser keep the
  // previous viewport's instances instead of flushing its queued scene.
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(size_t(count) * kFloats * sizeof(float)), data.data(), GL_STREAM_DRAW);
  glDrawElementsInstanced(GL_TRIANGLES, mesh.index_count, GL_UNSIGNED_INT, nullptr, count);
}

void MannequinRenderer::draw(const PixelRect& vp, const GlobalPose& pose, const ViewCamera& cam,
                             const MannequinLook& look) {
  if (pose.positions.size() < size_t(count) || vp.w <= 0 || vp.h <= 0) return;
  floor_colour_ = look.floor;
  build_instances(pose);
  glViewport(vp.x, vp.y, vp.w, vp.h);

  const Mat4 view = camera_view(cam);
  const float aspect = float(vp.w) / float(vp.h);
  Mat4 proj;
  if (cam.figure_height_px > 0) {
    // The standing figure spans [lo, hi] in y_view / -z_view: a focal length
    // t maps that to t·(hi − lo)·h/2 pixels; shifting y_ndc by −t·(lo + hi)/2
    // centres it (an off-axis frustum, so the viewpoint stays the camera's).
    const auto e = standing_extent(view);
    const double t = e[1] > e[0] ? 2.0 * cam.figure_height_px / ((e[1] - e[0]) * vp.h) : 1.0;
    proj = perspective_focal(float(t), aspect, 0.1f, 50.0f);
    proj(1, 2) = float(t * 0.5 * (e[0] + e[1]));
  } else {
    proj = perspective(float(cam.fov_deg * std::numbers::pi / 180.0), aspect, 0.1f, 50.0f);
  }
  const Mat4 view_proj = proj * view;
  const Eigen::Matrix3f vr = view.block<3, 3>(0, 0);
  // Key light high in front of the figure, from the camera's left; fill low from the right.
  const MannequinLight light;
  const Eigen::Vector3f key = (vr * Eigen::Vector3f(light.key_direction.data()).normalized()).normalized();
  const Eigen::Vector3f fill = (vr * Eigen::Vector3f(light.fill_direction.data()).normalized()).normalized();
  const Eigen::Vector3f up = vr * Eigen::Vector3f::UnitY();

  // Floor first, blended, without depth writes, so feet always stand on it.
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  glUseProgram(floor_program_);
  glUniformMatrix4fv(u_floor_view_proj_, 1, GL_FALSE, view_proj.data());
  draw_mesh(quad_, instances_.floor, instances_.floor_count);
  glDisable(GL_BLEND);

  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glFrontFace(GL_CCW);
  glUseProgram(body_program_);
  glUniformMatrix4fv(u_view_proj_, 1, GL_FALSE, view_proj.data());
  const Mat4 view_copy = view;
  glUniformMatrix4fv(u_view_, 1, GL_FALSE, view_copy.data());
  glUniform3f(u_key_, key.x(), key.y(), key.z());
  glUniform3f(u_fill_, fill.x(), fill.y(), fill.z());
  glUniform3f(u_up_, up.x(), up.y(), up.z());
  const Eigen::Vector3f half = (key + Eigen::Vector3f::UnitZ()).normalized();
  glUniform3f(u_half_, half.x(), half.y(), half.z());
  glUniform3f(u_wood_light_, look.wood_light[0], look.wood_light[1], look.wood_light[2]);
  glUniform3f(u_wood_dark_, look.wood_dark[0], look.wood_dark[1], look.wood_dark[2]);

  // Big torso parts first: early depth testing then skips what they hide.
  draw_mesh(sphere_, instances_.sphere, instances_.sphere_count);
  draw_mesh(cylinder_, instances_.cylinder, instances_.cylinder_count);
  draw_mesh(ball_, instances_.ball, instances_.ball_count);
  glBindVertexArray(0);
  glDisable(GL_CULL_FACE);
  glDisable(GL_DEPTH_TEST);
}

}  // namespace plm
