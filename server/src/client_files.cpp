#include "ballistic/server/client_files.h"

#include <zlib.h>

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace ballistic::server {
namespace {

std::string read_whole(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot read the client's file (scripts/build-web.sh builds the client)");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string gzip(const std::string& data) {
  z_stream z{};
  if (deflateInit2(&z, Z_BEST_COMPRESSION, Z_DEFLATED, 15 + 16, 9, Z_DEFAULT_STRATEGY) != Z_OK) throw std::runtime_error("zlib cannot start");
  std::string out(deflateBound(&z, static_cast<uLong>(data.size())), '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  z.avail_in = static_cast<uInt>(data.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  const int rc = deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  if (rc != Z_STREAM_END) throw std::runtime_error("zlib cannot compress the client");
  return out;
}

}  // namespace

ClientFiles::ClientFiles(const std::filesystem::path& folder) {
  const struct { const char* key; const char* file; const char* type; } parts[] = {
      {"", "client.html", "text/html; charset=utf-8"},  // the page, at /s/STUDY
      {"/client/ballistic_client.js", "ballistic_client.js", "text/javascript"},
      {"/client/ballistic_client.wasm", "ballistic_client.wasm", "application/wasm"},
  };
  for (const auto& p : parts) {
    ClientFile f{p.type, read_whole(folder / p.file), ""};
    f.gzipped = gzip(f.content);
    files_.emplace(p.key, std::move(f));
  }
}

const ClientFile* ClientFiles::find(const std::string& path, const std::string& study) const {
  const std::string key = path == "/s/" + study ? "" : path;
  if (!key.empty() && key.rfind("/client/", 0) != 0) return nullptr;
  const auto at = files_.find(key);
  return at == files_.end() ? nullptr : &at->second;
}

std::size_t ClientFiles::download_bytes() const {
  std::size_t n = 0;
  for (const auto& [key, f] : files_) n += f.gzipped.size();
  return n;
}

}  // namespace ballistic::server
