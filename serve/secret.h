#pragma once
// Secrets of plm-serve: unguessable session tokens, the admin token read from
// a file, and comparing a presented token without leaking its contents
// through timing.
#include <string>

#include "stimuli/result.h"

namespace plm::serve {

// 256 bits from the kernel's CSPRNG (getrandom(2)), as 64 lowercase hex digits.
std::string random_token();
// Whether `s` has the form random_token() makes (the only form a route accepts).
bool is_session_token(const std::string& s);

// Compares in time that depends only on the lengths, not on where the strings differ.
bool constant_time_equal(const std::string& a, const std::string& b);

// Reads the admin token: the file's first line, trailing whitespace removed.
// Errors name the file: missing, unreadable, empty, shorter than 16
// characters, or containing spaces or control characters.
Result<std::string> read_admin_token(const std::string& path);

}  // namespace plm::serve
