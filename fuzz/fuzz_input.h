#pragma once
// What the fuzz targets share: the readers take file paths, so each input is written to a file of
// this process first (in /dev/shm when there is one: no disk traffic per execution).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace agglofit::fuzz {

inline std::string InputPath(const std::string& name) {
  const std::string dir = std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path().string();
  return dir + "/agglofit_fuzz_" + std::to_string(getpid()) + "_" + name;
}

inline void WriteInput(const std::string& path, const char* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(data, static_cast<std::streamsize>(size));
}

}  // namespace agglofit::fuzz
