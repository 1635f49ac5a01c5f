// The participant's page and its program (scripts/build-web.sh builds them into
// build-web/client/), read once when the server starts, each held as it is and compressed. The
// page is at /s/STUDY (the link a recruiter hands out: /s/STUDY?participant=ID), its program
// under /client/.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>

namespace ballistic::server {

struct ClientFile {
  std::string type;     // its MIME type
  std::string content;  // as it is
  std::string gzipped;  // gzip-compressed
};

class ClientFiles {
 public:
  ClientFiles() = default;  // none: the server serves the API only
  // Reads client.html, ballistic_client.js and ballistic_client.wasm from `folder`; throws
  // std::runtime_error naming a file that is missing or unreadable.
  explicit ClientFiles(const std::filesystem::path& folder);
  // The file a GET of `path` gets in study `study`, or nothing (404).
  const ClientFile* find(const std::string& path, const std::string& study) const;
  bool empty() const { return files_.empty(); }
  // Bytes of all files, compressed: what a participant downloads.
  std::size_t download_bytes() const;

 private:
  std::map<std::string, ClientFile> files_;  // by path (/client/NAME); the page by ""
};

// The headers every client file is served with: the page's origin is isolated (COOP and COEP),
// which gives it a clock as fine as the browser has (performance.now() to 5 us, not 100 us).
inline constexpr const char* kOpenerPolicy = "same-origin";
inline constexpr const char* kEmbedderPolicy = "require-corp";

}  // namespace ballistic::server
