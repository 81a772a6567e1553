#include "persona/core/error.h"

namespace persona {

const char* to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::invalid_argument: return "invalid argument";
    case ErrorCode::io: return "I/O error";
    case ErrorCode::invalid_data: return "invalid data";
    case ErrorCode::unsupported: return "unsupported";
    case ErrorCode::device: return "device error";
    case ErrorCode::not_found: return "not found";
    case ErrorCode::internal: return "internal error";
  }
  return "error";
}

std::string Error::describe() const { return where.empty() ? message : where + ": " + message; }

void fail(ErrorCode code, std::string message, std::string where) {
  throw Exception(Error{code, std::move(message), std::move(where)});
}

}  // namespace persona
