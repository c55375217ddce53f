// Issue 13, in the window: a person fills in the participant form of the real
// plm-experiment with real X input (XTest keys and clicks on an X server of
// the test's own), the answers land in session.demographics, and the
// instructions, break and debrief screens come from UTF-8 files with Czech
// and German text. Screenshots of the form, the instructions and the break
// screen are kept in the test's folder (copied to $PLM_DOC_IMAGES when set,
// which is how docs/images/participant-form.png, instructions-unicode.png and
// break-screen.png were made; PLM_KEEP_TEST_DIR=1 keeps the folder).
#include <gtest/gtest.h>

#include <dlfcn.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "png_image.h"
#include "process.h"
#include "schema/session_db.h"
#include "stimuli/png.h"

namespace fs = std::filesystem;
using namespace plm::schema;
using namespace std::chrono_literals;

namespace {

const std::string kExe = PLM_BINARY_DIR "/experiment/plm-experiment";
using plm_test::Image;
using plm_test::load_png;
using plm_test::slurp;
using plm_test::TempDir;
using proc::on_display;
using proc::Xvfb;

// Keys and clicks through XTest (libX11 / libXtst loaded at run time, as in
// gl_input_test.cpp). Characters the keymap has no key for (ř, ň, ...) get a
// spare keycode of their own before the program under test connects, as
// xdotool does, so typing them is a plain key press.
struct XInput {
  void* x11 = nullptr;
  void* xtst = nullptr;
  void* dpy = nullptr;
  int (*close_display)(void*) = nullptr;
  int (*sync)(void*, int) = nullptr;
  int (*fake_button)(void*, unsigned, int, unsigned long) = nullptr;
  int (*fake_key)(void*, unsigned, int, unsigned long) = nullptr;
  int (*fake_motion)(void*, int, int, int, unsigned long) = nullptr;
  std::map<unsigned long, unsigned> keycode;  // keysym -> keycode (unshifted)

  bool open(const std::string& display, const std::u32string& characters) {
    x11 = dlopen("libX11.so.6", RTLD_NOW);
    xtst = dlopen("libXtst.so.6", RTLD_NOW);
    if (!x11 || !xtst) return false;
    auto open_display = reinterpret_cast<void* (*)(const char*)>(dlsym(x11, "XOpenDisplay"));
    auto display_keycodes = reinterpret_cast<int (*)(void*, int*, int*)>(dlsym(x11, "XDisplayKeycodes"));
    auto get_mapping =
        reinterpret_cast<unsigned long* (*)(void*, unsigned char, int, int*)>(dlsym(x11, "XGetKeyboardMapping"));
    auto change_mapping =
        reinterpret_cast<int (*)(void*, int, int, unsigned long*, int)>(dlsym(x11, "XChangeKeyboardMapping"));
    auto x_free = reinterpret_cast<int (*)(void*)>(dlsym(x11, "XFree"));
    close_display = reinterpret_cast<decltype(close_display)>(dlsym(x11, "XCloseDisplay"));
    sync = reinterpret_cast<decltype(sync)>(dlsym(x11, "XSync"));
    fake_button = reinterpret_cast<decltype(fake_button)>(dlsym(xtst, "XTestFakeButtonEvent"));
    fake_key = reinterpret_cast<decltype(fake_key)>(dlsym(xtst, "XTestFakeKeyEvent"));
    fake_motion = reinterpret_cast<decltype(fake_motion)>(dlsym(xtst, "XTestFakeMotionEvent"));
    if (!open_display || !display_keycodes || !get_mapping || !change_mapping || !x_free || !sync || !fake_button ||
        !fake_key || !fake_motion)
      return false;
    dpy = open_display(display.c_str());
    if (!dpy) return false;
    int lo = 0, hi = 0, per = 0;
    display_keycodes(dpy, &lo, &hi);
    unsigned long* map = get_mapping(dpy, static_cast<unsigned char>(lo), hi - lo + 1, &per);
    if (!map || per < 1) return false;
    std::vector<unsigned> spare;
    for (int k = lo; k <= hi; ++k) {
      const unsigned long* syms = map + size_t(k - lo) * size_t(per);
      if (syms[0] && !keycode.count(syms[0])) keycode[syms[0]] = unsigned(k);
      if (std::all_of(syms, syms + per, [](unsigned long s) { return s == 0; })) spare.push_back(unsigned(k));
    }
    x_free(map);
    for (char32_t c : characters) {
      const unsigned long ks = keysym(c);
      if (keycode.count(ks)) continue;
      if (spare.empty()) return false;
      std::vector<unsigned long> syms(size_t(per), ks);
      change_mapping(dpy, int(spare.back()), per, syms.data(), 1);
      keycode[ks] = spare.back();
      spare.pop_back();
    }
    sync(dpy, 0);
    return true;
  }
  static unsigned long keysym(char32_t c) {
    if ((c >= 0x20 && c <= 0x7E) || (c >= 0xA0 && c <= 0xFF)) return c;
    return 0x01000000UL | c;  // X11's keysym for any Unicode character
  }
  void key_sym(unsigned long ks) {
    fake_key(dpy, keycode.at(ks), 1, 0);
    fake_key(dpy, keycode.at(ks), 0, 0);
    sync(dpy, 0);
    std::this_thread::sleep_for(15ms);
  }
  void type(const std::u32string& s) {
    for (char32_t c : s) key_sym(keysym(c));
  }
  // The screen as the participant sees it now, as PNG (XGetImage of the root window).
  bool grab(const std::string& png, int w, int h) {
    struct XImagePrefix {
      int width, height, xoffset, format;
      char* data;
      int byte_order, bitmap_unit, bitmap_bit_order, bitmap_pad, depth, bytes_per_line, bits_per_pixel;
    };
    auto root = reinterpret_cast<unsigned long (*)(void*)>(dlsym(x11, "XDefaultRootWindow"));
    auto get_image = reinterpret_cast<XImagePrefix* (*)(void*, unsigned long, int, int, unsigned, unsigned,
                                                         unsigned long, int)>(dlsym(x11, "XGetImage"));
    if (!root || !get_image) return false;
    XImagePrefix* im = get_image(dpy, root(dpy), 0, 0, unsigned(w), unsigned(h), ~0UL, 2 /* ZPixmap */);
    if (!im || im->bits_per_pixel != 32) return false;
    std::vector<unsigned char> rgb(size_t(w) * size_t(h) * 3);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const auto* px = reinterpret_cast<const unsigned char*>(im->data + size_t(y) * size_t(im->bytes_per_line)) + 4 * x;
        for (int k = 0; k < 3; ++k) rgb[(size_t(y) * size_t(w) + size_t(x)) * 3 + size_t(k)] = px[2 - k];  // BGRX
      }
    return plm::write_png_rgb(png, w, h, rgb).ok();  // (the XImage is left to the process's end)
  }
  void click(int x, int y) {
    fake_motion(dpy, -1, x, y, 0);
    sync(dpy, 0);
    std::this_thread::sleep_for(20ms);
    fake_button(dpy, 1, 1, 0);
    fake_button(dpy, 1, 0, 0);
    sync(dpy, 0);
    std::this_thread::sleep_for(40ms);
  }
  ~XInput() {
    if (dpy) close_display(dpy);
  }
};

constexpr unsigned long kTab = 0xff09, kReturn = 0xff0d, kBackSpace = 0xff08, kEscape = 0xff1b;

struct Box {
  int x0, y0, x1, y1;
  int cx() const { return (x0 + x1) / 2; }
  int cy() const { return (y0 + y1) / 2; }
};

// The form's controls as the participant sees them: the regions filled with
// the controls' colour (the background darkened, 0.72 x 0.55 -> 101 of 255),
// top to bottom, left to right.
std::vector<Box> controls(const Image& im) {
  std::vector<char> mask(size_t(im.w) * size_t(im.h), 0);
  for (int y = 0; y < im.h; ++y)
    for (int x = 0; x < im.w; ++x) {
      const unsigned char* c = im.at(x, y);
      mask[size_t(y) * size_t(im.w) + size_t(x)] =
          std::abs(c[0] - 101) <= 2 && std::abs(c[1] - 101) <= 2 && std::abs(c[2] - 101) <= 2;
    }
  std::vector<Box> boxes;
  std::vector<std::pair<int, int>> stack;
  for (int y = 0; y < im.h; ++y)
    for (int x = 0; x < im.w; ++x) {
      if (!mask[size_t(y) * size_t(im.w) + size_t(x)]) continue;
      Box b{x, y, x, y};
      int area = 0;
      stack.push_back({x, y});
      mask[size_t(y) * size_t(im.w) + size_t(x)] = 0;
      while (!stack.empty()) {
        auto [px, py] = stack.back();
        stack.pop_back();
        ++area;
        b.x0 = std::min(b.x0, px), b.x1 = std::max(b.x1, px), b.y0 = std::min(b.y0, py), b.y1 = std::max(b.y1, py);
        for (auto [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
          const int nx = px + dx, ny = py + dy;
          if (nx < 0 || ny < 0 || nx >= im.w || ny >= im.h || !mask[size_t(ny) * size_t(im.w) + size_t(nx)]) continue;
          mask[size_t(ny) * size_t(im.w) + size_t(nx)] = 0;
          stack.push_back({nx, ny});
        }
      }
      if (area > 300) boxes.push_back(b);
    }
  std::sort(boxes.begin(), boxes.end(), [](const Box& a, const Box& b) {
    return std::abs(a.cy() - b.cy()) > 5 ? a.cy() < b.cy() : a.x0 < b.x0;
  });
  return boxes;
}

// Pixels whose colour differs from the background (0.55 grey) in a region.
int text_pixels(const Image& im, double x0, double x1, double y0, double y1) {
  int n = 0;
  for (int y = int(y0 * im.h); y < int(y1 * im.h); ++y)
    for (int x = int(x0 * im.w); x < int(x1 * im.w); ++x) n += std::abs(int(im.at(x, y)[0]) - 140) > 12;
  return n;
}

// The stored demographics ("" while NULL) and the number of answered attempts.
std::string demographics_in(const std::string& db) {
  auto d = SessionDb::open_read_only(db, SessionDb::ReadAccess::snapshot);
  if (!d.ok()) return "?";
  auto s = d->session();
  return s.ok() ? s->demographics_json : "?";
}
int answered_in(const std::string& db) {
  auto d = SessionDb::open_read_only(db, SessionDb::ReadAccess::snapshot);
  if (!d.ok()) return 0;
  auto a = d->attempts();
  int n = 0;
  if (a.ok())
    for (const auto& x : *a) n += x.outcome == Outcome::answered;
  return n;
}

bool loads(const std::string& png) { return load_png(png).w > 0; }

// Waits for the program to exit (SIGKILL after `seconds`).
int exit_within(pid_t pid, double seconds) {
  int status = 0;
  if (proc::poll_until([&] { return waitpid(pid, &status, WNOHANG) == pid; }, seconds))
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  kill(pid, SIGKILL);
  proc::wait_exit(pid);
  return -1;
}

// A short study: three form fields (Czech labels), two trials with a break
// after each, instructions / break / debrief from UTF-8 files.
std::string write_study(const TempDir& t) {
  t.write("pokyny.txt",
          "# Pokyny pro {participant}\n"
          "Uvidíte čtyři chodce. Klikněte na **dva**, kteří jdou nejpodobněji.\n"
          "Příliš žluťoučký kůň úpěl ďábelské ódy.\n\n"
          "## Für deutschsprachige Teilnehmer\n"
          "Wählen Sie die **zwei** Gestalten, die sich am ähnlichsten bewegen. Größe: egal, Straße: ß.\n\n"
          "Stiskněte libovolnou klávesu.\n");
  t.write("prestavka.txt", "# Přestávka · Pause\nHotovo {done} z {total}.\nKurze Pause – weiter mit einer Taste.\n");
  t.write("konec.txt", "# Děkujeme!\nVielen Dank für Ihre Teilnahme.");
  return t.write("study.json", R"json({"trials": 2, "fixation_s": 0.2, "time_limit_s": 30, "break_every_trials": 1,
    "end_screen_s": 0.2,
    "check": {"session_duration_s": 0.1, "latency_samples": 2},
    "texts": {"instructions_file": "pokyny.txt", "break_file": "prestavka.txt", "end_file": "konec.txt",
              "form": "# Než začneme · Bevor wir beginnen\nÚčastník: {participant}",
              "form_submit": "Pokračovat"},
    "demographics": [
      {"name": "age", "label": "Věk (roky)", "kind": "number", "min": 18, "max": 99, "required": true},
      {"name": "town", "label": "Bydliště", "kind": "text", "required": true},
      {"name": "handedness", "label": "Ruka", "kind": "choice", "options": ["levá", "pravá", "obě"]}]})json");
}

void keep_for_docs(const TempDir& t, const std::string& shot, const std::string& as) {
  if (const char* dir = std::getenv("PLM_DOC_IMAGES"))
    fs::copy_file(t.file("shots/" + shot), fs::path(dir) / as, fs::copy_options::overwrite_existing);
}

}  // namespace

TEST(GlForm, ParticipantFillsTheFormWithRealKeysAndClicksAndTheAnswersAreStored) {
  TempDir t;
  Xvfb x;
  if (!x.start(t.dir)) GTEST_SKIP() << "no Xvfb to run an X server of the test's own";
  XInput in;
  if (!in.open(x.display, U"0123456789 Plzeň"))
    GTEST_SKIP() << "libX11/libXtst or the XTEST extension not available";
  const std::string db = t.file("p.sqlite"), shots = t.file("shots");
  const pid_t pid = proc::spawn(kExe, {"--participant", "Jiří Dvořák", "--db", db, "--config", write_study(t),
                                       "--fullscreen", "--screenshots", shots},
                                t.file("p.out"), t.file("p.err"), on_display(x));
  auto fail_info = [&] { return slurp(t.file("p.err")) + slurp(t.file("p.out")); };
  ASSERT_TRUE(proc::poll_until([&] { return loads(shots + "/form.png"); }, 60)) << fail_info();
  const Image form = load_png(shots + "/form.png");
  ASSERT_EQ(form.w, 1024);
  // Age box, town box, three options, Continue.
  const std::vector<Box> b = controls(form);
  ASSERT_EQ(b.size(), 6u) << "controls found in form.png";
  const Box &age = b[0], &town = b[1], &both = b[4], &submit = b[5];
  EXPECT_TRUE(std::abs(b[2].cy() - both.cy()) < 3 && std::abs(b[3].cy() - both.cy()) < 3) << "options in one row";

  // Esc opens the pause overlay on the form too; C returns to it.
  in.key_sym(kEscape);
  in.type(U"c");
  // Continue on the empty form: refused (two required fields), problems shown.
  in.click(submit.cx(), submit.cy());
  ASSERT_TRUE(proc::poll_until([&] { return loads(shots + "/form-errors.png"); }, 10)) << fail_info();
  EXPECT_EQ(demographics_in(db), "");
  // The focus went to the age (the first problem): 7 is out of range.
  in.type(U"7");
  in.click(town.cx(), town.cy());
  in.type(U"Plzeň");
  in.click(both.cx(), both.cy());
  in.click(submit.cx(), submit.cy());
  std::this_thread::sleep_for(300ms);
  EXPECT_FALSE(fs::exists(shots + "/instructions.png")) << "a number out of range was accepted";
  EXPECT_EQ(demographics_in(db), "");
  // The form as the participant sees it now: typed Czech text, a picked
  // option, the problem beside the age.
  ASSERT_TRUE(in.grab(shots + "/form-filled.png", 1024, 768));
  // Corrected; then Tab past the town and the hand to the button, and Enter.
  in.click(age.cx(), age.cy());
  in.key_sym(kBackSpace);
  in.type(U"34");
  for (int i = 0; i < 3; ++i) in.key_sym(kTab);
  in.key_sym(kReturn);
  const bool accepted = proc::poll_until([&] { return loads(shots + "/instructions.png"); }, 10);
  if (!accepted) in.grab(shots + "/not-accepted.png", 1024, 768);
  ASSERT_TRUE(accepted) << fail_info();
  EXPECT_EQ(demographics_in(db), R"({"age":34,"town":"Plzeň","handedness":"obě"})");

  // Instructions -> trial 1 -> break -> trial 2 -> debrief, answered with clicks.
  auto answer = [&](int answered) {
    for (int k = 0; k < 20 && answered_in(db) < answered; ++k) {
      in.click(256 + 512 * (k % 2), 192 + 384 * ((k / 2) % 2));
      proc::poll_until([&] { return answered_in(db) >= answered; }, 0.3);
    }
    return answered_in(db) >= answered;
  };
  in.type(U" ");
  ASSERT_TRUE(proc::poll_until([&] { return loads(shots + "/trial.png"); }, 10)) << fail_info();
  ASSERT_TRUE(answer(1)) << fail_info();
  ASSERT_TRUE(proc::poll_until([&] { return loads(shots + "/break.png"); }, 10)) << fail_info();
  in.type(U" ");
  ASSERT_TRUE(answer(2)) << fail_info();
  ASSERT_EQ(exit_within(pid, 20), 0) << fail_info();

  auto d = SessionDb::open_read_only(db);
  ASSERT_TRUE(d.ok());
  const SessionInfo info = *d->session();
  EXPECT_EQ(info.status, SessionStatus::completed);
  EXPECT_EQ(info.participant, "Jiří Dvořák");
  EXPECT_EQ(info.demographics_json, R"({"age":34,"town":"Plzeň","handedness":"obě"})");
  std::vector<std::string> kinds;
  const auto events = *d->events();
  for (const auto& e : events) kinds.push_back(e.kind + (e.detail == "form" ? "(form)" : ""));
  EXPECT_NE(std::find(kinds.begin(), kinds.end(), "pause(form)"), kinds.end());
  EXPECT_NE(std::find(kinds.begin(), kinds.end(), "participant_form"), kinds.end());
  // The recorded configuration holds the texts from the files.
  EXPECT_NE(info.config_json.find("Příliš žluťoučký kůň"), std::string::npos);

  // The screens: the instructions' text spans the middle, the break is text too.
  const Image instructions = load_png(shots + "/instructions.png"), brk = load_png(shots + "/break.png");
  EXPECT_GT(text_pixels(instructions, 0.1, 0.9, 0.3, 0.7), 2000);
  EXPECT_GT(text_pixels(brk, 0.2, 0.8, 0.35, 0.65), 500);
  EXPECT_TRUE(loads(shots + "/end.png"));
  keep_for_docs(t, "form-filled.png", "participant-form.png");
  keep_for_docs(t, "instructions.png", "instructions-unicode.png");
  keep_for_docs(t, "break.png", "break-screen.png");
}

// Esc on the form, then Q: the session ends aborted as on any screen, with
// no answers stored and nothing typed into the form by the Q.
TEST(GlForm, EscapeThenQuitOnTheFormAbortsTheSession) {
  TempDir t;
  Xvfb x;
  if (!x.start(t.dir)) GTEST_SKIP() << "no Xvfb to run an X server of the test's own";
  XInput in;
  if (!in.open(x.display, U"q")) GTEST_SKIP() << "libX11/libXtst or the XTEST extension not available";
  const std::string db = t.file("q.sqlite"), shots = t.file("shots");
  const pid_t pid = proc::spawn(kExe, {"--participant", "Q1", "--db", db, "--config", write_study(t), "--fullscreen",
                                       "--screenshots", shots},
                                t.file("q.out"), t.file("q.err"), on_display(x));
  ASSERT_TRUE(proc::poll_until([&] { return loads(shots + "/form.png"); }, 60)) << slurp(t.file("q.err"));
  in.key_sym(kEscape);
  in.type(U"q");
  EXPECT_EQ(exit_within(pid, 20), 3) << slurp(t.file("q.err"));
  auto d = SessionDb::open_read_only(db);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->session()->status, SessionStatus::aborted);
  EXPECT_EQ(d->session()->demographics_json, "");
  bool quit = false;
  const auto events = *d->events();
  for (const auto& e : events) quit = quit || (e.kind == "abort" && e.detail == "quit");
  EXPECT_TRUE(quit);
  EXPECT_NE(slurp(t.file("q.out")).find("--resume"), std::string::npos);
}
