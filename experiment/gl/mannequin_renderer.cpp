#include "experiment/gl/mannequin_renderer.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "experiment/gl/gl_util.h"
#include "stimuli/mannequin.h"

namespace plm {

namespace {

using namespace mannequin_joint;
constexpr int kFloats = 20;  // per instance: 3 x (rotation column, translation), scale+taper, extra
constexpr double kPi = 3.14159265358979323846;

// Body shape of the mannequin, metres. Limb segments run from a joint to its
// child joint and taper from r0 to r1.
struct Segment {
  int from, to;
  float r0, r1;
  float shade;
};
constexpr Segment kSegments[] = {
    {neck, head, 0.042f, 0.038f, 0.96f},
    {upperarm_l, forearm_l, 0.047f, 0.038f, 1.0f}, {upperarm_r, forearm_r, 0.047f, 0.038f, 1.0f},
    {forearm_l, hand_l, 0.037f, 0.027f, 1.0f},     {forearm_r, hand_r, 0.037f, 0.027f, 1.0f},
    {thigh_l, calf_l, 0.074f, 0.050f, 1.0f},       {thigh_r, calf_r, 0.074f, 0.050f, 1.0f},
    {calf_l, foot_l, 0.050f, 0.033f, 1.0f},        {calf_r, foot_r, 0.050f, 0.033f, 1.0f},
};

// Ellipsoids fixed in a joint's frame: centre offset and radii in that frame.
// Joint balls are ellipsoids with equal radii, drawn a little darker, like the
// hinges of an artist's mannequin.
struct Blob {
  int joint;
  float cx, cy, cz;
  float rx, ry, rz;
  float shade;
};
constexpr Blob kBlobs[] = {
    {head, 0.0f, 0.105f, 0.012f, 0.077f, 0.108f, 0.092f, 1.0f},
    {chest, 0.0f, 0.115f, -0.005f, 0.150f, 0.150f, 0.098f, 1.0f},
    {spine, 0.0f, 0.070f, 0.0f, 0.118f, 0.095f, 0.085f, 0.97f},
    {pelvis, 0.0f, -0.025f, -0.005f, 0.150f, 0.105f, 0.100f, 1.0f},
    {hand_l, 0.0f, -0.080f, 0.006f, 0.021f, 0.085f, 0.043f, 1.0f},
    {hand_r, 0.0f, -0.080f, 0.006f, 0.021f, 0.085f, 0.043f, 1.0f},
    {foot_l, 0.0f, -0.048f, 0.045f, 0.044f, 0.034f, 0.105f, 1.0f},
    {foot_r, 0.0f, -0.048f, 0.045f, 0.044f, 0.034f, 0.105f, 1.0f},
    {toe_l, 0.0f, -0.004f, 0.022f, 0.040f, 0.022f, 0.042f, 1.0f},
    {toe_r, 0.0f, -0.004f, 0.022f, 0.040f, 0.022f, 0.042f, 1.0f},
    {upperarm_l, 0, 0, 0, 0.051f, 0.051f, 0.051f, 0.88f}, {upperarm_r, 0, 0, 0, 0.051f, 0.051f, 0.051f, 0.88f},
    {forearm_l, 0, 0, 0, 0.040f, 0.040f, 0.040f, 0.88f},  {forearm_r, 0, 0, 0, 0.040f, 0.040f, 0.040f, 0.88f},
    {hand_l, 0, 0, 0, 0.029f, 0.029f, 0.029f, 0.88f},     {hand_r, 0, 0, 0, 0.029f, 0.029f, 0.029f, 0.88f},
    {thigh_l, 0, 0, 0, 0.074f, 0.074f, 0.074f, 0.88f},    {thigh_r, 0, 0, 0, 0.074f, 0.074f, 0.074f, 0.88f},
    {calf_l, 0, 0, 0, 0.052f, 0.052f, 0.052f, 0.88f},     {calf_r, 0, 0, 0, 0.052f, 0.052f, 0.052f, 0.88f},
    {foot_l, 0, 0, 0, 0.035f, 0.035f, 0.035f, 0.88f},     {foot_r, 0, 0, 0, 0.035f, 0.035f, 0.035f, 0.88f},
    {neck, 0, 0, 0, 0.044f, 0.044f, 0.044f, 0.88f},
};
constexpr int kSegmentCount = sizeof(kSegments) / sizeof(kSegments[0]);
constexpr int kBlobCount = sizeof(kBlobs) / sizeof(kBlobs[0]);
// The first four (head, chest, abdomen, pelvis) are big on screen and get the
// finer mesh; hands, feet and joint balls are small and get a coarse one.
constexpr int kBigBlobs = 4;
constexpr int kFloorCount = 4;  // floor disc, pelvis shadow, two foot shadows

const char* kBodyVertex = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 i_c0;     // rotation column 0, translation x
layout(location = 3) in vec4 i_c1;     // rotation column 1, translation y
layout(location = 4) in vec4 i_c2;     // rotation column 2, translation z
layout(location = 5) in vec4 i_scale;  // scale xyz, taper (radius at y=1 / at y=0)
layout(location = 6) in vec4 i_extra;  // grain seed, shade
uniform mat4 u_view_proj;
uniform mat4 u_view;
uniform vec3 u_key;   // view-space direction towards the key light
uniform vec3 u_fill;  // view-space direction towards the fill light
uniform vec3 u_up;    // view-space world up
uniform vec3 u_half;  // view-space half vector of key light and view direction
uniform vec3 u_key_colour, u_fill_colour, u_sky, u_ground;
out vec3 v_light;   // diffuse light, linear
out float v_spec;   // varnish highlight
out vec3 v_local;   // metres in the part's own frame (grain runs along y)
out vec2 v_extra;
void main() {
  mat3 R = mat3(i_c0.xyz, i_c1.xyz, i_c2.xyz);
  vec3 T = vec3(i_c0.w, i_c1.w, i_c2.w);
  float taper = mix(1.0, i_scale.w, a_pos.y);
  vec3 local = a_pos * i_scale.xyz * vec3(taper, 1.0, taper);
  // Normal of a scaled and tapered surface: inverse scale, plus the cone slope.
  vec3 n = a_normal / i_scale.xyz;
  n.y -= (i_scale.w - 1.0) / i_scale.y * length(a_normal.xz);
  vec3 world = R * local + T;
  vec3 N = normalize(mat3(u_view) * (R * n));
  // Lighting per vertex (the software rasteriser's fragment budget goes to
  // the grain): wrapped diffuse key, weak fill, sky/ground ambient.
  float key = clamp(dot(N, u_key) * 0.8 + 0.2, 0.0, 1.0);
  float fill = clamp(dot(N, u_fill) * 0.7 + 0.3, 0.0, 1.0);
  float hemi = 0.5 + 0.5 * dot(N, u_up);
  // Light is summed in linear space and sent gamma-encoded (gamma 2): the
  // display value sqrt(albedo^2 * light) is then albedo * sqrt(light), one
  // multiply per fragment instead of three square roots.
  v_light = sqrt(u_key_colour * key + u_fill_colour * fill + mix(u_ground, u_sky, hemi));
  // Satin varnish: a broad, weak highlight (cosine to the 16th by squaring),
  // added in display space.
  float h = max(dot(N, u_half), 0.0);
  h *= h; h *= h; h *= h; h *= h;
  v_spec = h * 0.05;
  v_local = local;
  v_extra = i_extra.xy;
  gl_Position = u_view_proj * vec4(world, 1.0);
}
)";

const char* kBodyFragment = R"(#version 330 core
in vec3 v_light;
in float v_spec;
in vec3 v_local;
in vec2 v_extra;
uniform vec3 u_wood_light;
uniform vec3 u_wood_dark;
out vec4 o_colour;
void main() {
  // Growth rings: distance from an off-centre axis along the part, warped by
  // a slow sine, light and dark wood alternating.
  vec3 p = v_local + v_extra.x * vec3(0.37, 1.91, 0.73);
  float warp = sin(p.y * 9.0 + p.x * 23.0 + p.z * 17.0);
  float rings = fract(length(p.xz + vec2(0.06, 0.13)) * 26.0 + warp * 0.35 + p.y * 0.8);
  float late = smoothstep(0.0, 0.3, rings) * (1.0 - smoothstep(0.5, 1.0, rings));
  vec3 albedo = mix(u_wood_dark, u_wood_light, 0.55 + 0.45 * late) * v_extra.y;
  o_colour = vec4(albedo * v_light + vec3(v_spec), 1.0);
}
)";

const char* kFloorVertex = R"(#version 330 core
layout(location = 0) in vec3 a_pos;    // unit quad in x,z: [-1, 1]
layout(location = 2) in vec4 i_shape;  // centre x, centre z, radius x, radius z
layout(location = 3) in vec4 i_colour; // rgb, peak alpha
layout(location = 4) in vec4 i_edge;   // hardness: where the fade starts, 0..1
uniform mat4 u_view_proj;
out vec2 v_uv;
out vec4 v_colour;
out float v_hard;
void main() {
  v_uv = a_pos.xz;
  v_colour = i_colour;
  v_hard = i_edge.x;
  vec3 world = vec3(i_shape.x + a_pos.x * i_shape.z, 0.0, i_shape.y + a_pos.z * i_shape.w);
  gl_Position = u_view_proj * vec4(world, 1.0);
}
)";

const char* kFloorFragment = R"(#version 330 core
in vec2 v_uv;
in vec4 v_colour;
in float v_hard;
out vec4 o_colour;
void main() {
  float d = length(v_uv);
  float a = v_colour.a * (1.0 - smoothstep(v_hard, 1.0, d));
  if (a <= 0.0) discard;
  o_colour = vec4(v_colour.rgb, a);
}
)";

// Unit sphere, #V = (stacks+1)(slices+1), positions = normals.
void sphere_mesh(int stacks, int slices, std::vector<float>& v, std::vector<unsigned>& idx) {
  for (int i = 0; i <= stacks; ++i) {
    const double th = kPi * i / stacks;
    for (int j = 0; j <= slices; ++j) {
      const double ph = 2 * kPi * j / slices;
      const float x = float(std::sin(th) * std::cos(ph)), y = float(std::cos(th)), z = float(std::sin(th) * std::sin(ph));
      v.insert(v.end(), {x, y, z, x, y, z});
    }
  }
  for (int i = 0; i < stacks; ++i)
    for (int j = 0; j < slices; ++j) {
      const unsigned a = i * (slices + 1) + j, b = a + slices + 1;
      idx.insert(idx.end(), {a, a + 1, b, a + 1, b + 1, b});
    }
}

// Open unit cylinder along +Y from y = 0 to y = 1, radius 1, in `rings`
// bands (one is enough: a cone's normal is the same at both ends).
void cylinder_mesh(int rings, int slices, std::vector<float>& v, std::vector<unsigned>& idx) {
  for (int i = 0; i <= rings; ++i) {
    const float y = float(i) / rings;
    for (int j = 0; j <= slices; ++j) {
      const double ph = 2 * kPi * j / slices;
      const float x = float(std::cos(ph)), z = float(std::sin(ph));
      v.insert(v.end(), {x, y, z, x, 0.0f, z});
    }
  }
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < slices; ++j) {
      const unsigned a = i * (slices + 1) + j, b = a + slices + 1;
      idx.insert(idx.end(), {a, b, a + 1, a + 1, b, b + 1});
    }
}

// Shared vertex layout: position (0), normal (1); instance attributes 2..6.
void upload_mesh(unsigned& vao, unsigned& vbo, unsigned& ebo, unsigned& inst, const std::vector<float>& v,
                 const std::vector<unsigned>& idx, int max_instances) {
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
}

// One instance: rotation columns R (3x3), translation t, scale, taper, seed, shade.
void put_instance(float* o, const Eigen::Matrix3d& R, const Vec3& t, float sx, float sy, float sz, float taper,
                  float seed, float shade) {
  for (int c = 0; c < 3; ++c) {
    o[4 * c + 0] = float(R(0, c));
    o[4 * c + 1] = float(R(1, c));
    o[4 * c + 2] = float(R(2, c));
    o[4 * c + 3] = float(t[c]);
  }
  o[12] = sx, o[13] = sy, o[14] = sz, o[15] = taper;
  o[16] = seed, o[17] = shade, o[18] = 0, o[19] = 0;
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
  const float yaw = float(cam.yaw_deg * kPi / 180.0);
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
  auto body = link_program(kBodyVertex, kBodyFragment, "mannequin body");
  if (!body) return body.error();
  body_program_ = *body;
  auto floor = link_program(kFloorVertex, kFloorFragment, "mannequin floor");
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
  glUseProgram(body_program_);
  glUniform3f(glGetUniformLocation(body_program_, "u_key_colour"), 1.05f, 1.0f, 0.94f);
  glUniform3f(glGetUniformLocation(body_program_, "u_fill_colour"), 0.19f, 0.21f, 0.24f);
  glUniform3f(glGetUniformLocation(body_program_, "u_sky"), 0.30f, 0.31f, 0.33f);
  glUniform3f(glGetUniformLocation(body_program_, "u_ground"), 0.16f, 0.15f, 0.14f);
  glUseProgram(0);

  std::vector<float> v;
  std::vector<unsigned> idx;
  // Triangle count dominates the cost on a software rasteriser, so meshes are
  // as lean as a sub-pixel silhouette allows at 1080p: a regular n-gon of
  // radius r pixels strays r(1 - cos(pi/n)) from the circle, under a pixel for
  // the chest (r ~ 25 px, n = 12) and the limbs and joints (r < 13 px, n = 8-10).
  sphere_mesh(8, 12, v, idx);
  upload_mesh(sphere_.vao, sphere_.vbo, sphere_.ebo, sphere_.instances, v, idx, kBigBlobs);
  sphere_.index_count = int(idx.size());
  sphere_vertices_ = v;
  v.clear(), idx.clear();
  sphere_mesh(5, 8, v, idx);
  upload_mesh(ball_.vao, ball_.vbo, ball_.ebo, ball_.instances, v, idx, kBlobCount - kBigBlobs);
  ball_.index_count = int(idx.size());
  ball_vertices_ = v;
  v.clear(), idx.clear();
  cylinder_mesh(1, 10, v, idx);
  upload_mesh(cylinder_.vao, cylinder_.vbo, cylinder_.ebo, cylinder_.instances, v, idx, kSegmentCount);
  cylinder_.index_count = int(idx.size());
  cylinder_vertices_ = v;
  v = {-1, 0, -1, 0, 1, 0, 1, 0, -1, 0, 1, 0, 1, 0, 1, 0, 1, 0, -1, 0, 1, 0, 1, 0};
  idx = {0, 3, 1, 1, 3, 2};
  upload_mesh(quad_.vao, quad_.vbo, quad_.ebo, quad_.instances, v, idx, kFloorCount);
  quad_.index_count = 6;
  sphere_data_.assign(size_t(kBigBlobs) * kFloats, 0.0f);
  ball_data_.assign(size_t(kBlobCount - kBigBlobs) * kFloats, 0.0f);
  cylinder_data_.assign(size_t(kSegmentCount) * kFloats, 0.0f);
  floor_data_.assign(size_t(kFloorCount) * kFloats, 0.0f);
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
  add(sphere_vertices_, sphere_data_, sphere_count_);
  add(ball_vertices_, ball_data_, ball_count_);
  add(cylinder_vertices_, cylinder_data_, cylinder_count_);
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
  const double focal = 1.0 / std::tan(cam.fov_deg * kPi / 180.0 / 2);
  return focal * (e[1] - e[0]) * vp.h / 2.0;
}

void MannequinRenderer::build_instances(const GlobalPose& pose) {
  const auto& P = pose.positions;
  const auto& Q = pose.rotations;
  // Limbs: Y along the bone, X from the parent joint's frame made orthogonal to it.
  cylinder_count_ = 0;
  for (int i = 0; i < kSegmentCount; ++i) {
    const Segment& s = kSegments[i];
    const Vec3 d = P[s.to] - P[s.from];
    const double len = d.norm();
    const Vec3 y = len > 1e-9 ? Vec3(d / len) : Vec3::UnitY();
    Vec3 x = Q[s.from] * Vec3::UnitX();
    x = (x - x.dot(y) * y);
    if (x.norm() < 1e-6) x = y.unitOrthogonal();
    x.normalize();
    Eigen::Matrix3d R;
    R.col(0) = x, R.col(1) = y, R.col(2) = x.cross(y);
    put_instance(&cylinder_data_[size_t(cylinder_count_++) * kFloats], R, P[s.from], s.r0, float(len), s.r0,
                 s.r1 / s.r0, float(i) * 0.61f, s.shade);
  }
  // Ellipsoids ride on their joint's global frame.
  sphere_count_ = ball_count_ = 0;
  for (int i = 0; i < kBlobCount; ++i) {
    const Blob& b = kBlobs[i];
    const Eigen::Matrix3d R = Q[b.joint].toRotationMatrix();
    const Vec3 c = P[b.joint] + R * Vec3(b.cx, b.cy, b.cz);
    float* o = i < kBigBlobs ? &sphere_data_[size_t(sphere_count_++) * kFloats]
                             : &ball_data_[size_t(ball_count_++) * kFloats];
    put_instance(o, R, c, b.rx, b.ry, b.rz, 1.0f, float(i) * 0.43f,
                 b.shade);
  }
  // Floor: a fixed faint disc (the walker walks in place on it), a soft
  // shadow under the pelvis and one under each foot that fades as it lifts.
  floor_count_ = 0;
  auto put_floor = [&](float cx, float cz, float rx, float rz, Rgb c, float a, float hard) {
    float* o = &floor_data_[size_t(floor_count_++) * kFloats];
    o[0] = cx, o[1] = cz, o[2] = rx, o[3] = rz;
    o[4] = c[0], o[5] = c[1], o[6] = c[2], o[7] = a;
    o[8] = hard, o[9] = o[10] = o[11] = 0;
  };
  put_floor(0, 0, 0.62f, 0.62f, floor_colour_, 0.6f, 0.85f);  // half-blended: a subtle cue
  put_floor(float(P[pelvis].x()), float(P[pelvis].z()), 0.28f, 0.24f, {0, 0, 0}, 0.22f, 0.0f);
  for (int f : {foot_l, foot_r}) {
    const Vec3 c = P[f] + Q[f] * Vec3(0, 0, 0.06);
    const float lift = float(std::clamp(P[f].y() - 0.08, 0.0, 0.3) / 0.3);
    put_floor(float(c.x()), float(c.z()), 0.09f, 0.15f, {0, 0, 0}, 0.45f * (1.0f - lift), 0.0f);
  }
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
    proj = perspective(float(cam.fov_deg * kPi / 180.0), aspect, 0.1f, 50.0f);
  }
  const Mat4 view_proj = proj * view;
  const Eigen::Matrix3f vr = view.block<3, 3>(0, 0);
  // Key light high in front of the figure, from the camera's left; fill low from the right.
  const Eigen::Vector3f key = (vr * Eigen::Vector3f(0.55f, 0.75f, 0.55f).normalized()).normalized();
  const Eigen::Vector3f fill = (vr * Eigen::Vector3f(-0.7f, 0.2f, 0.4f).normalized()).normalized();
  const Eigen::Vector3f up = vr * Eigen::Vector3f::UnitY();

  // Floor first, blended, without depth writes, so feet always stand on it.
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  glUseProgram(floor_program_);
  glUniformMatrix4fv(u_floor_view_proj_, 1, GL_FALSE, view_proj.data());
  draw_mesh(quad_, floor_data_, floor_count_);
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
  draw_mesh(sphere_, sphere_data_, sphere_count_);
  draw_mesh(cylinder_, cylinder_data_, cylinder_count_);
  draw_mesh(ball_, ball_data_, ball_count_);
  glBindVertexArray(0);
  glDisable(GL_CULL_FACE);
  glDisable(GL_DEPTH_TEST);
}

}  // namespace plm
