#include "experiment/mannequin_model.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "stimuli/mannequin.h"

namespace plm {

namespace {

using namespace mannequin_joint;

// Body shape of the mannequin, metres. Limb segments run from a joint to its
// child joint and taper from r0 to r1.
constexpr MannequinSegment kSegments[] = {
    {neck, head, 0.042f, 0.038f, 0.96f},
    {upperarm_l, forearm_l, 0.047f, 0.038f, 1.0f}, {upperarm_r, forearm_r, 0.047f, 0.038f, 1.0f},
    {forearm_l, hand_l, 0.037f, 0.027f, 1.0f},     {forearm_r, hand_r, 0.037f, 0.027f, 1.0f},
    {thigh_l, calf_l, 0.074f, 0.050f, 1.0f},       {thigh_r, calf_r, 0.074f, 0.050f, 1.0f},
    {calf_l, foot_l, 0.050f, 0.033f, 1.0f},        {calf_r, foot_r, 0.050f, 0.033f, 1.0f},
};

// Ellipsoids fixed in a joint's frame: centre offset and radii in that frame.
// Joint balls are ellipsoids with equal radii, drawn a little darker, like the
// hinges of an artist's mannequin.
constexpr MannequinBlob kBlobs[] = {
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
UnitMesh sphere_mesh(int stacks, int slices) {
  UnitMesh m;
  std::vector<float>& v = m.vertices;
  std::vector<unsigned>& idx = m.indices;
  for (int i = 0; i <= stacks; ++i) {
    const double th = std::numbers::pi * i / stacks;
    for (int j = 0; j <= slices; ++j) {
      const double ph = 2 * std::numbers::pi * j / slices;
      const float x = float(std::sin(th) * std::cos(ph)), y = float(std::cos(th)), z = float(std::sin(th) * std::sin(ph));
      v.insert(v.end(), {x, y, z, x, y, z});
    }
  }
  for (int i = 0; i < stacks; ++i)
    for (int j = 0; j < slices; ++j) {
      const unsigned a = i * (slices + 1) + j, b = a + slices + 1;
      idx.insert(idx.end(), {a, a + 1, b, a + 1, b + 1, b});
    }
  return m;
}

// Open unit cylinder along +Y from y = 0 to y = 1, radius 1, in `rings`
// bands (one is enough: a cone's normal is the same at both ends).
UnitMesh cylinder_mesh(int rings, int slices) {
  UnitMesh m;
  std::vector<float>& v = m.vertices;
  std::vector<unsigned>& idx = m.indices;
  for (int i = 0; i <= rings; ++i) {
    const float y = float(i) / rings;
    for (int j = 0; j <= slices; ++j) {
      const double ph = 2 * std::numbers::pi * j / slices;
      const float x = float(std::cos(ph)), z = float(std::sin(ph));
      v.insert(v.end(), {x, y, z, x, 0.0f, z});
    }
  }
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < slices; ++j) {
      const unsigned a = i * (slices + 1) + j, b = a + slices + 1;
      idx.insert(idx.end(), {a, b, a + 1, a + 1, b, b + 1});
    }
  return m;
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

}  // namespace

std::span<const MannequinSegment> mannequin_segments() { return kSegments; }
std::span<const MannequinBlob> mannequin_blobs() { return kBlobs; }

const MannequinMeshes& mannequin_meshes() {
  // Triangle count dominates the cost on a software rasteriser, so meshes are
  // as lean as a sub-pixel silhouette allows at 1080p: a regular n-gon of
  // radius r pixels strays r(1 - cos(pi/n)) from the circle, under a pixel for
  // the chest (r ~ 25 px, n = 12) and the limbs and joints (r < 13 px, n = 8-10).
  static const MannequinMeshes meshes{
      sphere_mesh(8, 12), sphere_mesh(5, 8), cylinder_mesh(1, 10),
      {{-1, 0, -1, 0, 1, 0, 1, 0, -1, 0, 1, 0, 1, 0, 1, 0, 1, 0, -1, 0, 1, 0, 1, 0}, {0, 3, 1, 1, 3, 2}}};
  return meshes;
}

namespace {
Rgb scaled_colour(const Rgb& c, double k) {
  return {float(std::clamp(c[0] * k, 0.0, 1.0)), float(std::clamp(c[1] * k, 0.0, 1.0)),
          float(std::clamp(c[2] * k, 0.0, 1.0))};
}

}  // namespace

Rgb wood_light_of(const Rgb& wood) { return scaled_colour(wood, 1.12); }
Rgb wood_dark_of(const Rgb& wood) { return scaled_colour(wood, 0.80); }

MannequinShaders mannequin_shaders() { return {kBodyVertex, kBodyFragment, kFloorVertex, kFloorFragment}; }

void build_mannequin_instances(const GlobalPose& pose, const Rgb& floor_colour, MannequinInstances& out) {
  out.sphere.resize(size_t(kMannequinBigBlobs) * kInstanceFloats);
  out.ball.resize(size_t(kBlobCount - kMannequinBigBlobs) * kInstanceFloats);
  out.cylinder.resize(size_t(kSegmentCount) * kInstanceFloats);
  out.floor.resize(size_t(kMannequinFloorParts) * kInstanceFloats);
  const auto& P = pose.positions;
  const auto& Q = pose.rotations;
  // Limbs: Y along the bone, X from the parent joint's frame made orthogonal to it.
  out.cylinder_count = 0;
  for (int i = 0; i < kSegmentCount; ++i) {
    const MannequinSegment& s = kSegments[i];
    const Vec3 d = P[s.to] - P[s.from];
    const double len = d.norm();
    const Vec3 y = len > 1e-9 ? Vec3(d / len) : Vec3::UnitY();
    Vec3 x = Q[s.from] * Vec3::UnitX();
    x = (x - x.dot(y) * y);
    if (x.norm() < 1e-6) x = y.unitOrthogonal();
    x.normalize();
    Eigen::Matrix3d R;
    R.col(0) = x, R.col(1) = y, R.col(2) = x.cross(y);
    put_instance(&out.cylinder[size_t(out.cylinder_count++) * kInstanceFloats], R, P[s.from], s.r0, float(len), s.r0,
                 s.r1 / s.r0, float(i) * 0.61f, s.shade);
  }
  // Ellipsoids ride on their joint's global frame.
  out.sphere_count = out.ball_count = 0;
  for (int i = 0; i < kBlobCount; ++i) {
    const MannequinBlob& b = kBlobs[i];
    const Eigen::Matrix3d R = Q[b.joint].toRotationMatrix();
    const Vec3 c = P[b.joint] + R * Vec3(b.cx, b.cy, b.cz);
    float* o = i < kMannequinBigBlobs ? &out.sphere[size_t(out.sphere_count++) * kInstanceFloats]
                                      : &out.ball[size_t(out.ball_count++) * kInstanceFloats];
    put_instance(o, R, c, b.rx, b.ry, b.rz, 1.0f, float(i) * 0.43f, b.shade);
  }
  // Floor: a fixed faint disc (the walker walks in place on it), a soft
  // shadow under the pelvis and one under each foot that fades as it lifts.
  out.floor_count = 0;
  auto put_floor = [&](float cx, float cz, float rx, float rz, Rgb c, float a, float hard) {
    float* o = &out.floor[size_t(out.floor_count++) * kInstanceFloats];
    o[0] = cx, o[1] = cz, o[2] = rx, o[3] = rz;
    o[4] = c[0], o[5] = c[1], o[6] = c[2], o[7] = a;
    o[8] = hard, o[9] = o[10] = o[11] = 0;
  };
  put_floor(0, 0, 0.62f, 0.62f, floor_colour, 0.6f, 0.85f);  // half-blended: a subtle cue
  put_floor(float(P[pelvis].x()), float(P[pelvis].z()), 0.28f, 0.24f, {0, 0, 0}, 0.22f, 0.0f);
  for (int f : {foot_l, foot_r}) {
    const Vec3 c = P[f] + Q[f] * Vec3(0, 0, 0.06);
    const float lift = float(std::clamp(P[f].y() - 0.08, 0.0, 0.3) / 0.3);
    put_floor(float(c.x()), float(c.z()), 0.09f, 0.15f, {0, 0, 0}, 0.45f * (1.0f - lift), 0.0f);
  }
}

}  // namespace plm
