#include "semap/base/error.hpp"

#include "semap/base/text.hpp"

namespace semap {

InputError::InputError(const std::string& path, int line, const std::string& reason)
    : Error(Excerpt(path, 300) + ":" + std::to_string(line) + ": " + reason), path_(path), line_(line) {}

InputError::InputError(const std::string& path, const std::string& reason)
    : Error(Excerpt(path, 300) + ": " + reason), path_(path) {}

UsageError::UsageError(const std::string& field, const std::string& reason)
    : Error(field + ": " + reason), field_(field) {}

}  // namespace semap
