#pragma once
// What the fuzz targets and their replay test (tests/faults/fuzz_replay_test.cc) share: the
// loaders under test read files (their public entry points take a path), so an input is first
// written to one scratch file per process (/dev/shm keeps that off the disk); a broken promise
// is a ContractViolation, which the libFuzzer entry point turns into a crash and the replay
// test into a failure.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <string>

namespace kinetune::fuzz {

/// A promise of the code under test does not hold for this input.
class ContractViolation : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

[[noreturn]] inline void Violation(const std::string& what) { throw ContractViolation(what); }

/// Writes `data` to this process's scratch file for `suffix` and returns its path.
inline std::string WriteInput(const std::uint8_t* data, std::size_t size,
                              const std::string& suffix) {
  static const std::string dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
  const std::string path = dir + "/kinetune-fuzz-" + std::to_string(getpid()) + suffix;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) throw std::runtime_error("fuzz: cannot write the scratch file " + path);
  return path;
}

}  // namespace kinetune::fuzz
