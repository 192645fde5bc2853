// Exceptions thrown at the library's boundary. Each message names the file or
// field and the problem, so that a user can act on it; the CLI catches them
// once and prints the message.
#pragma once

#include <stdexcept>
#include <string>

namespace agronav {

// Base of every agronav error.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An input (image, video, annotation, model) is missing, corrupt or unusable.
class InputError : public Error {
 public:
  using Error::Error;
};

// A configuration value is invalid; the message names the field and the rule.
class ConfigError : public Error {
 public:
  using Error::Error;
};

// An output cannot be written.
class OutputError : public Error {
 public:
  using Error::Error;
};

// A long run ended early at the user's request (Ctrl-C): what it had done
// is kept, and the message says how to continue it.
class Interrupted : public Error {
 public:
  using Error::Error;
};

}  // namespace agronav
