// The command line and output folder every fuzz/<topic>/make_seeds.cc shares: `make_seeds DIR
// [DATA_DIR]` empties and recreates DIR, then writes seed_0, seed_1, ... into it. DATA_DIR, where a
// topic takes one, is an optional folder of real files under ../shared/data that the topic copies
// seeds from; those files are copied into DIR (a build folder) and never enter the repository.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace fuzz {

class SeedWriter {
 public:
  // Parses argv as `DIR`, or as `DIR [data_dir_usage]` when data_dir_usage is given (its name in
  // the usage line, e.g. "TUM_LOG_DIR"). Any other argument count prints the usage line to stderr
  // and exits 2. Removes DIR and everything in it, then creates it empty. A DATA_DIR that is given
  // but is not a folder is noted on stdout and data_dir() is then empty.
  SeedWriter(int argc, char** argv, const char* data_dir_usage = nullptr) {
    const bool takes_data = data_dir_usage != nullptr;
    if (argc != 2 && !(takes_data && argc == 3)) {
      if (takes_data) {
        std::fprintf(stderr, "usage: %s DIR [%s]\n", argv[0], data_dir_usage);
      } else {
        std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
      }
      std::exit(2);
    }
    dir_ = argv[1];
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    if (argc == 3) {
      if (std::filesystem::is_directory(argv[2])) {
        data_dir_ = argv[2];
      } else {
        std::printf("make_seeds: %s absent: generated seeds only\n", argv[2]);
      }
    }
  }

  // Writes `bytes` as the next generated seed, DIR/seed_<count()><extension> (extension with its
  // dot, e.g. ".json", or empty).
  void Write(std::string_view bytes, std::string_view extension = "") {
    std::ofstream(dir_ / ("seed_" + std::to_string(count_++) + std::string(extension)),
                  std::ios::binary)
        .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  void Write(std::span<const uint8_t> bytes, std::string_view extension = "") {
    Write(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), extension);
  }

  // The output folder, for seeds copied under their own names.
  const std::filesystem::path& dir() const { return dir_; }
  // DATA_DIR when it was given and is a folder.
  const std::optional<std::filesystem::path>& data_dir() const { return data_dir_; }
  // How many seeds Write has written.
  int count() const { return count_; }

  // Prints how many seeds Write wrote, for the fixture's log; returns main's exit status 0.
  int Finish() const {
    std::printf("make_seeds: %d generated seeds in %s\n", count_, dir_.c_str());
    return 0;
  }

 private:
  std::filesystem::path dir_;
  std::optional<std::filesystem::path> data_dir_;
  int count_ = 0;
};

}  // namespace fuzz
