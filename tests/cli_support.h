// Running the ballistic program from tests: exit status, stdout and stderr.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "support.h"

namespace fs = std::filesystem;

namespace {

struct Outcome { int status; std::string out, err; };

Outcome run(const std::string& args) {
  const fs::path err_file = fs::temp_directory_path() / ("ballistic-cli-" + std::to_string(::getpid()) + ".err");
  const std::string cmd = std::string(BALLISTIC_EXE) + " " + args + " 2>" + err_file.string();
  Outcome r{};
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream e(err_file);
  r.err.assign(std::istreambuf_iterator<char>(e), {});
  fs::remove(err_file);
  return r;
}

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("ballistic-cli-test-" + std::to_string(::getpid())) / name;
  fs::remove_all(d);  // left by an earlier process of the same pid
  fs::create_directories(d);
  return d;
}

std::string quoted(const fs::path& p) {
  std::string q = "'";
  q.append(p.string()).append("'");
  return q;
}

}  // namespace

