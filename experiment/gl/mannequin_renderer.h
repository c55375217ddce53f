#pragma once
// Draws the neutral wooden mannequin (plm::mannequin_skeleton()) in one
// viewport: tapered limb segments, joint spheres and ellipsoid head, chest,
// pelvis, hands and feet, shaded as varnished wood under a soft key/fill
// light, standing on a faint floor disc with soft contact shadows. The parts,
// meshes, light and shaders are experiment/mannequin_model.h (no GL there),
// which plm-serve sends to the browser too.
// Needs a current OpenGL 3.3 core context for every call but the free
// functions; one instance per context.
#include <array>
#include <vector>

#include "experiment/mannequin_model.h"
#include "stimuli/forward_kinematics.h"
#include "stimuli/result.h"

namespace plm {

// Orbit camera looking at the walker (who faces +Z, stands on y = 0).
struct ViewCamera {
  double distance_m = 4.2;        // horizontal distance from the figure's vertical axis
  double height_m = 1.05;         // eye height above the floor
  double target_height_m = 0.88;  // height of the point looked at
  double fov_deg = 30.0;          // vertical field of view
  double yaw_deg = 30.0;          // 0 = seen from the front, positive = from the figure's left
  // Sizing in pixels (experiment/visual_angle.h turns degrees into them):
  // when above 0, fov_deg is ignored and the projection makes the mannequin
  // standing in its rest pose on the floor at the origin span exactly this many
  // pixels from its lowest to its highest drawn point, centred vertically in
  // the viewport. Walking figures then vary by a few per cent over the cycle.
  double figure_height_px = 0;
};

struct MannequinLook {
  Rgb background{0.50f, 0.50f, 0.50f};
  Rgb floor{0.56f, 0.56f, 0.56f};
  Rgb wood_light{0.80f, 0.63f, 0.43f};
  Rgb wood_dark{0.60f, 0.42f, 0.25f};
};

// Pixel rectangle, origin bottom-left (OpenGL viewport convention).
struct PixelRect {
  int x = 0, y = 0, w = 0, h = 0;
};

// Quadrant of screen position p (0 top-left, 1 top-right, 2 bottom-left,
// 3 bottom-right) in a framebuffer of fb_w by fb_h pixels.
PixelRect quadrant_rect(int position, int fb_w, int fb_h);

// Screen position (0..3) under a point given in window coordinates (origin
// top-left, as GLFW reports the cursor) of a window of win_w by win_h; -1
// outside the window.
int quadrant_at(double x, double y, int win_w, int win_h);

// Centre of quadrant `position` in window coordinates (origin top-left).
std::array<double, 2> quadrant_centre(int position, int win_w, int win_h);

class MannequinRenderer {
 public:
  MannequinRenderer() = default;
  MannequinRenderer(const MannequinRenderer&) = delete;
  MannequinRenderer& operator=(const MannequinRenderer&) = delete;
  ~MannequinRenderer();  // frees GL objects; the context must still be current

  // Compiles the shaders and uploads the unit meshes. Fails with a message
  // (file "opengl") when a shader does not compile.
  Status init();

  // Draws `pose` (global FK pose of the mannequin) into `viewport` with the
  // given camera. Sets glViewport and depth state itself; does not clear.
  void draw(const PixelRect& viewport, const GlobalPose& pose, const ViewCamera& camera,
            const MannequinLook& look);

  // Frees GL objects early (context current). Safe to call twice.
  void release();

  // Height in pixels of the standing mannequin (rest pose, sole to crown as
  // drawn) in `viewport` with `camera` (after init()).
  double standing_height_px(const PixelRect& viewport, const ViewCamera& camera) const;

 private:
  struct Mesh {
    unsigned vao = 0, vbo = 0, ebo = 0, instances = 0;
    int index_count = 0;
  };
  void build_instances(const GlobalPose& pose);
  // The drawn vertices of the standing mannequin, world frame (init()).
  void compute_standing_points();
  // Lowest and highest y_view / -z_view over those vertices for `view`.
  std::array<double, 2> standing_extent(const Eigen::Matrix4f& view) const;
  void draw_mesh(const Mesh& mesh, const std::vector<float>& data, int count);

  unsigned body_program_ = 0, floor_program_ = 0;
  Mesh sphere_, ball_, cylinder_, quad_;
  // Per-instance data (experiment/mannequin_model.h), refilled per draw.
  MannequinInstances instances_;
  Rgb floor_colour_{};
  std::vector<Vec3> standing_points_;
  // Uniform locations.
  int u_view_proj_ = -1, u_view_ = -1, u_key_ = -1, u_fill_ = -1, u_up_ = -1, u_wood_light_ = -1,
      u_wood_dark_ = -1, u_floor_view_proj_ = -1, u_half_ = -1;
};

}  // namespace plm
