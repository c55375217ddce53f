#pragma once
// Input files at the boundary: what a path names (a regular file or, said
// plainly, what else), reading it with memory bounded by its size, and text
// from a file made safe to quote in a one-line message. Shared by every reader
// (BVH, JSON, joint maps, manifests).
#include <cstddef>
#include <string>
#include <string_view>

#include "stimuli/result.h"

namespace plm {

// Whether `path` names a regular file (after symbolic links); otherwise an
// error saying what it is: no such file, a directory, a FIFO, a device, a
// socket, a dangling symbolic link or a symbolic-link loop. `what` names the
// expected kind in messages ("no such BVH file"). Never throws.
Status check_input_file(const std::string& path, const std::string& what);

// Bytes a read_input_file string holds allocated past its end (capacity()
// >= size() + kInputPadding): what simdjson reads past a document, so it
// parses the text in place instead of copying it.
constexpr size_t kInputPadding = 64;

// The whole file, after check_input_file, in one allocation of its size
// (plus kInputPadding); refused when larger than `max_bytes` (memory follows
// what the file holds).
Result<std::string> read_input_file(const std::string& path, const std::string& what,
                                    unsigned long long max_bytes);

// `text` with control bytes, DEL and invalid UTF-8 shown as \xNN, so a
// message quoting file content stays one readable line.
std::string printable(std::string_view text);

// `v` with `digits` digits after the point ("0.49"), for measures in messages.
std::string fixed_digits(double v, int digits = 2);

}  // namespace plm
