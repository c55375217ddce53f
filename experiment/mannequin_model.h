#pragma once
// The wooden mannequin as data, without OpenGL: its parts (tapered limb
// segments and ellipsoids riding on joints), the unit meshes they are drawn
// from, how each part follows a pose (the per-instance transforms), the floor
// disc and contact shadows, the light, and the GLSL sources of its shaders.
// The lab's renderer (experiment/gl/mannequin_renderer.h) draws exactly this;
// plm-serve sends the same data to the browser (serve/stimulus_payload.h), so
// both draw the same figure by construction.
#include <array>
#include <span>
#include <vector>

#include "stimuli/forward_kinematics.h"

namespace plm {

using Rgb = std::array<float, 3>;  // display colour, each in [0, 1]

// A limb segment runs from joint `from` to joint `to`, tapering from radius r0
// to r1 (metres); `shade` darkens its albedo.
struct MannequinSegment {
  int from, to;
  float r0, r1;
  float shade;
};

// An ellipsoid fixed in a joint's global frame: centre offset and radii in
// that frame (metres). Joint balls have equal radii and a darker shade.
struct MannequinBlob {
  int joint;
  float cx, cy, cz;
  float rx, ry, rz;
  float shade;
};

std::span<const MannequinSegment> mannequin_segments();
std::span<const MannequinBlob> mannequin_blobs();
// The first blobs (head, chest, abdomen, pelvis) are big on screen and are
// drawn from the fine sphere; the others from the coarse ball.
constexpr int kMannequinBigBlobs = 4;
constexpr int kMannequinFloorParts = 4;  // floor disc, pelvis shadow, two foot shadows

// An indexed triangle mesh: 6 floats per vertex (position, normal).
struct UnitMesh {
  std::vector<float> vertices;
  std::vector<unsigned> indices;
};

// The unit meshes the parts are drawn from.
struct MannequinMeshes {
  UnitMesh sphere;    // radius 1, fine (big blobs)
  UnitMesh ball;      // radius 1, coarse (small blobs and joint balls)
  UnitMesh cylinder;  // radius 1, open, y from 0 to 1 (limb segments)
  UnitMesh quad;      // x, z in [-1, 1] at y = 0 (floor disc and shadows)
};
const MannequinMeshes& mannequin_meshes();

// Per-instance data as the shaders read it, kInstanceFloats floats each:
// body parts: rotation columns with the translation as 4th component (12),
// scale xyz and taper (radius at y = 1 over radius at y = 0), grain seed and
// shade (2), 2 unused; floor parts: centre x, z, radius x, z, rgb and peak
// alpha, hardness (where the fade starts, 0..1), 11 unused.
constexpr int kInstanceFloats = 20;
struct MannequinInstances {
  std::vector<float> sphere, ball, cylinder, floor;
  int sphere_count = 0, ball_count = 0, cylinder_count = 0, floor_count = 0;
};
// The instances of `pose` (global FK pose of the mannequin), the floor disc
// in `floor_colour`.
void build_mannequin_instances(const GlobalPose& pose, const Rgb& floor_colour, MannequinInstances& out);

// The fixed light: warm key high in front from the camera's left, cool weak
// fill low from the right, sky/ground ambient. Directions in world space
// (towards the light) as seen by a camera in front of the figure; the
// renderer turns them into view space with the view's rotation.
struct MannequinLight {
  Rgb key_colour{1.05f, 1.0f, 0.94f};
  Rgb fill_colour{0.19f, 0.21f, 0.24f};
  Rgb sky{0.30f, 0.31f, 0.33f};
  Rgb ground{0.16f, 0.15f, 0.14f};
  std::array<float, 3> key_direction{0.55f, 0.75f, 0.55f};
  std::array<float, 3> fill_direction{-0.7f, 0.2f, 0.4f};
};

// Light and dark wood around the configured mean colour (the study's
// `colours.wood`): the grain's range.
Rgb wood_light_of(const Rgb& wood);
Rgb wood_dark_of(const Rgb& wood);

// GLSL sources of the body and floor shaders, "#version 330 core" (the
// browser replaces that line with "#version 300 es" and a precision).
struct MannequinShaders {
  const char* body_vertex;
  const char* body_fragment;
  const char* floor_vertex;
  const char* floor_fragment;
};
MannequinShaders mannequin_shaders();

}  // namespace plm
