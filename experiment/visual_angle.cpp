#include "experiment/visual_angle.h"
#include "experiment/number_text.h"

#include <cmath>
#include <cstdio>
#include <numbers>

namespace plm::experiment {
namespace {

double rad(double deg) { return deg * std::numbers::pi / 180.0; }
double deg(double rad) { return rad * 180.0 / std::numbers::pi; }

// A number in [lo, hi] or null (null resets `out`).
void optional_number(JsonObjectReader& r, const std::string& key, std::optional<double>& out, double lo, double hi) {
  const nlohmann::json* v = r.value(key);
  if (!v) return;
  if (v->is_null()) return out.reset();
  if (!v->is_number()) return r.fail(key, "expected a number or null, found " + json_type_name(*v));
  const double x = v->get<double>();
  if (!std::isfinite(x) || x < lo || x > hi)
    return r.fail(key, "expected a number in [" + short_number(lo) + ", " + short_number(hi) + "] or null");
  out = x;
}

nlohmann::json opt(const std::optional<double>& x) { return x ? nlohmann::json(*x) : nlohmann::json(nullptr); }

nlohmann::json monitor_json(const MonitorSize& m) {
  return {{"name", m.name},
          {"width_px", m.width_px},
          {"height_px", m.height_px},
          {"reported_width_mm", m.width_mm},
          {"reported_height_mm", m.height_mm}};
}

}  // namespace

void read_viewing_config(JsonObjectReader& r, ViewingConfig& v) {
  optional_number(r, "distance_cm", v.distance_cm, 1, 100000);
  optional_number(r, "screen_width_cm", v.screen_width_cm, 1, 100000);
  r.boolean("use_monitor_size", v.use_monitor_size);
  r.number("walker_height_deg", v.walker_height_deg, 0.1, 120);
  r.number("grid_spacing_deg", v.grid_spacing_deg, 0.1, 120);
}

nlohmann::json to_json(const ViewingConfig& v) {
  return {{"distance_cm", opt(v.distance_cm)},
          {"screen_width_cm", opt(v.screen_width_cm)},
          {"use_monitor_size", v.use_monitor_size},
          {"walker_height_deg", v.walker_height_deg},
          {"grid_spacing_deg", v.grid_spacing_deg}};
}

ScreenGeometry resolve_screen_geometry(const ViewingConfig& v, const MonitorSize& m, double fb_px_per_screen_px) {
  ScreenGeometry g;
  if (!v.distance_cm) {
    g.unknown_reason = "no viewing distance (viewing.distance_cm)";
    return g;
  }
  if (v.screen_width_cm) {
    g.width_cm = *v.screen_width_cm;
    g.width_source = "config";
  } else if (v.use_monitor_size) {
    if (m.width_mm <= 0) {
      g.unknown_reason = "the monitor reports no physical size (viewing.use_monitor_size); set viewing.screen_width_cm";
      return g;
    }
    g.width_cm = m.width_mm / 10.0;
    g.width_source = "monitor";
  } else {
    g.unknown_reason = "no physical screen width (viewing.screen_width_cm, or viewing.use_monitor_size)";
    return g;
  }
  if (m.width_px <= 0) {
    g.unknown_reason = "the monitor's resolution is unknown";
    return g;
  }
  g.known = true;
  g.distance_cm = *v.distance_cm;
  g.px_per_cm = m.width_px * (fb_px_per_screen_px > 0 ? fb_px_per_screen_px : 1.0) / g.width_cm;
  return g;
}

double angle_between_deg(double x0, double y0, double x1, double y1, double d) {
  // atan2(|p × q|, p · q) of the rays p = (x0, y0, d), q = (x1, y1, d): the
  // same as acos(p·q / |p||q|) but exact also for small angles.
  const double dot = x0 * x1 + y0 * y1 + d * d;
  const double cx = y0 * d - d * y1, cy = d * x1 - x0 * d, cz = x0 * y1 - y0 * x1;
  return deg(std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), dot));
}

double centred_size_cm(double deg_, double d) { return 2.0 * d * std::tan(rad(deg_) / 2.0); }

DegreeLayout degree_layout(const ViewingConfig& v, const ScreenGeometry& g, int fb_w, int fb_h) {
  DegreeLayout L;
  const double d = g.distance_cm;
  L.px_per_cm = g.px_per_cm;
  L.px_per_deg = g.px_per_cm * centred_size_cm(1.0, d);
  L.screen_width_deg = deg(2.0 * std::atan(g.width_cm / (2.0 * d)));
  // Rays to (a, a, d) and (-a, a, d): cos s = d² / (2a² + d²).
  const double s = rad(v.grid_spacing_deg);
  const double a = d * std::sqrt(std::max(0.0, (1.0 / std::cos(s) - 1.0) / 2.0));
  L.offset_cm = a;
  L.spacing_px = 2.0 * a * g.px_per_cm;
  L.eccentricity_deg = angle_between_deg(0, 0, a, a, d);
  // The segment (a, a ± h/2): its angle grows monotonically with h.
  const double want = v.walker_height_deg;
  double lo = 0, hi = centred_size_cm(want, d);
  while (angle_between_deg(a, a - hi / 2, a, a + hi / 2, d) < want && hi < 1e9) hi *= 2;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (angle_between_deg(a, a - mid / 2, a, a + mid / 2, d) < want ? lo : hi) = mid;
  }
  L.walker_height_cm = 0.5 * (lo + hi);
  L.walker_height_px = L.walker_height_cm * g.px_per_cm;
  const double cx = fb_w / 2.0, cy = fb_h / 2.0, ap = a * g.px_per_cm;
  L.centres = {{{cx - ap, cy + ap}, {cx + ap, cy + ap}, {cx - ap, cy - ap}, {cx + ap, cy - ap}}};
  // The standing figure within a square of its height around its centre.
  const double reach = ap + L.walker_height_px / 2;
  L.fits = reach <= fb_w / 2.0 + 0.5 && reach <= fb_h / 2.0 + 0.5;
  return L;
}

nlohmann::json stimulus_size_json(const ViewingConfig& v, const MonitorSize& m, const ScreenGeometry& g, int fb_w,
                                  int fb_h, double pixel_walker_height_px) {
  nlohmann::json j;
  j["viewing_distance_cm"] = opt(v.distance_cm);
  j["monitor"] = monitor_json(m);
  j["framebuffer_px"] = {fb_w, fb_h};
  if (!g.known) {
    j["units"] = "pixels";
    j["reason"] = g.unknown_reason;
    j["screen_width_cm"] = opt(v.screen_width_cm);
    j["walker_height_px"] = pixel_walker_height_px;
    return j;
  }
  const DegreeLayout L = degree_layout(v, g, fb_w, fb_h);
  j["units"] = "degrees";
  j["screen_width_cm"] = g.width_cm;
  j["screen_width_source"] = g.width_source;
  j["px_per_cm"] = L.px_per_cm;
  j["px_per_deg"] = L.px_per_deg;
  j["screen_width_deg"] = L.screen_width_deg;
  j["walker_height_deg"] = v.walker_height_deg;
  j["walker_height_cm"] = L.walker_height_cm;
  j["walker_height_px"] = L.walker_height_px;
  j["grid_spacing_deg"] = v.grid_spacing_deg;
  j["grid_spacing_cm"] = 2 * L.offset_cm;
  j["grid_spacing_px"] = L.spacing_px;
  j["walker_eccentricity_deg"] = L.eccentricity_deg;
  // Window pixels, origin top left (as in a screenshot).
  nlohmann::json centres = nlohmann::json::array();
  for (const auto& c : L.centres) centres.push_back({c[0], fb_h - c[1]});
  j["walker_centres_px"] = centres;
  j["fits"] = L.fits;
  return j;
}

std::string pixels_only_warning(const ScreenGeometry& g) {
  return "warning: stimulus sizes are in pixels only (" + g.unknown_reason +
         "): the default layout fills the window with the 2x2 grid; set viewing.distance_cm and "
         "viewing.screen_width_cm to size walkers in degrees of visual angle";
}

std::string layout_warning(const ViewingConfig& v, const ScreenGeometry& g, int fb_w, int fb_h) {
  if (!g.known) return pixels_only_warning(g);
  const DegreeLayout L = degree_layout(v, g, fb_w, fb_h);
  if (L.fits) return "";
  char b[320];
  std::snprintf(b, sizeof b,
                "warning: the 2x2 grid in degrees does not fit the %dx%d window: walkers %.0f px high, %.0f px "
                "left, right, above and below its centre, are cut off (viewing.walker_height_deg %g, "
                "viewing.grid_spacing_deg %g, %.1f px/deg)",
                fb_w, fb_h, L.walker_height_px, L.spacing_px / 2, v.walker_height_deg, v.grid_spacing_deg,
                L.px_per_deg);
  return b;
}

}  // namespace plm::experiment
