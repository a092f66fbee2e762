#include "kinetune/toolbox/study/machine.h"

#include <sys/utsname.h>

#include <fstream>
#include <thread>

namespace kinetune::toolbox {

std::string MachineDescription() {
  std::string cpu;
  std::ifstream info("/proc/cpuinfo");
  for (std::string line; cpu.empty() && std::getline(info, line);) {
    if (line.rfind("model name", 0) != 0) continue;
    const std::size_t colon = line.find(':');
    if (colon != std::string::npos) cpu = line.substr(line.find_first_not_of(' ', colon + 1));
  }
  std::string out = cpu.empty() ? "unknown CPU" : cpu;
  out += ", " + std::to_string(std::thread::hardware_concurrency()) + " logical cores";
  utsname name{};
  if (::uname(&name) == 0) {
    out += std::string(", ") + name.sysname + " " + name.release + " " + name.machine;
  }
  return out;
}

}  // namespace kinetune::toolbox
