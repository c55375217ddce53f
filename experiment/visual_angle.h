#pragma once
// Stimulus size in degrees of visual angle (docs/plm-experiment.md, "Sizes in
// degrees of visual angle"). No OpenGL here: the window front end resolves the
// physical screen, this file turns degrees into framebuffer pixels, and the
// mannequin renderer sets its projection so the standing mannequin spans the
// pixel height computed here.
//
// Geometry: the eye looks perpendicularly at the centre of the window from
// `distance_cm`; pixels are square; a pixel is width_cm / width_px wide. A
// size s on the screen centred on the line of sight subtends exactly
// θ = 2·atan(s / 2d) (not the small-angle s/d). Off the line of sight the
// angle between two screen points p, q (cm, from the window centre) is the
// angle between the rays (p, d) and (q, d): acos((p·q + d²) / (|(p,d)|·|(q,d)|)).
#include <array>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "stimuli/json_reader.h"

namespace plm::experiment {

// The study configuration's "viewing" object.
struct ViewingConfig {
  std::optional<double> distance_cm;      // eye to the screen centre; null: unknown (sizes in pixels)
  std::optional<double> screen_width_cm;  // physical width of the monitor's visible image
  // When screen_width_cm is null: take the width the monitor reports (EDID,
  // glfwGetMonitorPhysicalSize). Often rounded to a centimetre: measure it.
  bool use_monitor_size = false;
  double walker_height_deg = 10.0;  // the standing mannequin, sole to crown
  double grid_spacing_deg = 14.0;   // between the centres of horizontal or vertical neighbours
};

// Reads the "viewing" object's keys into `v` (the reader reports errors).
void read_viewing_config(JsonObjectReader& r, ViewingConfig& v);
nlohmann::json to_json(const ViewingConfig& v);

// What the window front end knows of the monitor the window is on.
struct MonitorSize {
  int width_px = 0, height_px = 0;  // its video mode, screen pixels
  int width_mm = 0, height_mm = 0;  // as it reports them (0: unknown)
  std::string name;
};

// The physical screen, when enough is known to size stimuli in degrees.
struct ScreenGeometry {
  bool known = false;
  double distance_cm = 0;
  double width_cm = 0;          // physical width used
  std::string width_source;     // "config" (viewing.screen_width_cm) or "monitor" (as reported)
  double px_per_cm = 0;         // framebuffer pixels per centimetre
  std::string unknown_reason;   // when !known: why sizes are in pixels only
};

// Resolves the geometry; `fb_px_per_screen_px` is the framebuffer's pixels per
// screen coordinate (1 except on HiDPI displays).
ScreenGeometry resolve_screen_geometry(const ViewingConfig& v, const MonitorSize& m, double fb_px_per_screen_px = 1.0);

// The exact angle, degrees, between the rays from the eye to two screen
// points (cm from the window centre) at viewing distance d (cm).
double angle_between_deg(double x0, double y0, double x1, double y1, double d);
// Size on the screen, cm, of a stimulus of `deg` degrees centred on the line of sight: 2·d·tan(θ/2).
double centred_size_cm(double deg, double d);

// The 2x2 grid in degrees, in framebuffer pixels.
struct DegreeLayout {
  double px_per_cm = 0;
  double px_per_deg = 0;          // at the window centre: px_per_cm · 2·d·tan(0.5°)
  double screen_width_deg = 0;    // the monitor's width seen from the eye: 2·atan(W / 2d)
  double offset_cm = 0;           // walker centres at (±offset, ±offset) from the window centre
  double spacing_px = 0;          // 2·offset: centre to centre of neighbours, pixels
  double eccentricity_deg = 0;    // angle from the line of sight to each walker centre
  double walker_height_cm = 0;    // screen length of the standing mannequin
  double walker_height_px = 0;
  // Centres by screen position (0 top left, 1 top right, 2 bottom left, 3 bottom right),
  // framebuffer pixels, origin bottom-left (OpenGL).
  std::array<std::array<double, 2>, 4> centres{};
  bool fits = true;  // every standing walker (a square of its height around its centre) lies inside the framebuffer
};

// Centres: the four walkers sit at (±a, ±a) with a = d·sqrt((sec s − 1) / 2),
// so that the rays to horizontal (and to vertical) neighbours meet at exactly
// s = grid_spacing_deg. Height: the vertical screen segment centred on a
// walker's centre whose ends subtend exactly walker_height_deg there (solved
// by bisection; a little longer than 2·d·tan(θ/2) off the line of sight).
DegreeLayout degree_layout(const ViewingConfig& v, const ScreenGeometry& g, int fb_w, int fb_h);

// What a session records (session.stimulus_size): the distance, the physical
// width and where it came from, pixels per degree and the resulting sizes; in
// pixels only, why, and the standing mannequin's height in pixels
// (`pixel_walker_height_px`, measured by the renderer).
nlohmann::json stimulus_size_json(const ViewingConfig& v, const MonitorSize& m, const ScreenGeometry& g, int fb_w,
                                  int fb_h, double pixel_walker_height_px);

// One line for stderr when sizes are in pixels only, or when the grid in
// degrees does not fit the window; "" when there is nothing to warn about.
std::string pixels_only_warning(const ScreenGeometry& g);
std::string layout_warning(const ViewingConfig& v, const ScreenGeometry& g, int fb_w, int fb_h);

}  // namespace plm::experiment
