#pragma once
// What an API call answers: an HTTP status and a JSON body. Errors carry a
// stable machine-readable `error` code and a message for people.
#include <string>

#include <nlohmann/json.hpp>

namespace plm::serve {

struct ApiReply {
  int status = 200;
  nlohmann::json body = nlohmann::json::object();
};

inline ApiReply api_error(int status, const std::string& code, const std::string& message) {
  return {status, {{"error", code}, {"message", message}}};
}

}  // namespace plm::serve
