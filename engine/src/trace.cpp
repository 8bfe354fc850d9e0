#include "trace.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "vantage/engine/error.hpp"

namespace vantage::detail {
namespace {

// Length of the valid UTF-8 sequence starting at text[i], or 0 when it is invalid
// (bad lead byte, truncated, overlong, surrogate or above U+10FFFF).
std::size_t utf8_length(std::string_view text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char lead = byte(i);
  std::size_t n = 0;
  unsigned min = 0;
  if (lead >= 0xC2 && lead <= 0xDF) {
    n = 2;
    min = 0x80;
  } else if (lead >= 0xE0 && lead <= 0xEF) {
    n = 3;
    min = 0x800;
  } else if (lead >= 0xF0 && lead <= 0xF4) {
    n = 4;
    min = 0x10000;
  } else {
    return 0;
  }
  if (i + n > text.size()) return 0;
  unsigned code = lead & (0x3F >> (n - 1));
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
    code = (code << 6) | (byte(i + k) & 0x3F);
  }
  if (code < min || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF)) return 0;
  return n;
}

void append_number(std::string& out, double value) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", value);
  out += buf;
}

void append_thread_name(std::string& out, int tid, const std::string& name) {
  out += "{\"name\":\"thread_name\",\"ph\":\"M\",\"pid\":1,\"tid\":" + std::to_string(tid) +
         ",\"args\":{\"name\":";
  append_json_string(out, name);
  out += "}},\n";
}

void append_job(std::string& out, const JobReport& job) {
  out += "{\"name\":";
  append_json_string(out, job.name);
  out += ",\"cat\":";
  append_json_string(out, to_string(job.resource));
  out += ",\"ph\":\"X\",\"pid\":1,\"tid\":" + std::to_string(job.metrics.thread) + ",\"ts\":";
  append_number(out, job.metrics.start_s * 1e6);
  out += ",\"dur\":";
  append_number(out, job.metrics.wall_time_s * 1e6);
  out += ",\"args\":{\"id\":" + std::to_string(job.id) + ",\"outcome\":";
  append_json_string(out, to_string(job.outcome));
  out += ",\"units_done\":" + std::to_string(job.metrics.units_done) +
         ",\"units_total\":" + std::to_string(job.metrics.units_total) + ",\"cpu_time_ms\":";
  append_number(out, job.metrics.cpu_time_s * 1e3);
  if (!job.error.empty()) {
    out += ",\"error\":";
    append_json_string(out, job.error);
  }
  out += "}}";
}

}  // namespace

void append_json_string(std::string& out, std::string_view text) {
  static const char hex[] = "0123456789abcdef";
  out += '"';
  for (std::size_t i = 0; i < text.size();) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c >= 0x80) {
      const std::size_t n = utf8_length(text, i);
      if (n == 0) {
        out += "\\ufffd";
        ++i;
      } else {
        out.append(text.substr(i, n));
        i += n;
      }
      continue;
    }
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      default:
        if (c < 0x20) {
          out += "\\u00";
          out += hex[c >> 4];
          out += hex[c & 0xF];
        } else {
          out += static_cast<char>(c);
        }
    }
    ++i;
  }
  out += '"';
}

TraceFile::TraceFile(std::string path) : path_(std::move(path)), temp_path_(path_ + ".tmp") {
  out_.open(temp_path_, std::ios::binary | std::ios::trunc);
  if (!out_) {
    throw bad_input("cannot create the trace file", ErrorLocation{.file = path_});
  }
}

TraceFile::~TraceFile() {
  if (committed_) return;
  out_.close();
  std::error_code ignored;
  std::filesystem::remove(temp_path_, ignored);
}

void TraceFile::commit(const RunReport& report, int cpu_threads, int io_threads) {
  std::string text = "{\"traceEvents\":[\n";
  text += "{\"name\":\"process_name\",\"ph\":\"M\",\"pid\":1,\"args\":{\"name\":\"vantage engine\"}},\n";
  for (int i = 0; i < cpu_threads; ++i) {
    append_thread_name(text, i, "cpu worker " + std::to_string(i));
  }
  for (int i = 0; i < io_threads; ++i) {
    append_thread_name(text, cpu_threads + i, "io worker " + std::to_string(i));
  }
  bool first = true;
  for (const JobReport& job : report.jobs) {
    if (job.metrics.thread < 0) continue;  // never ran: nothing to draw
    if (!first) text += ",\n";
    append_job(text, job);
    first = false;
  }
  // The metadata lines end with a comma; an empty trace needs something after it.
  if (first) text.resize(text.size() - 2);
  text += "\n],\"displayTimeUnit\":\"ms\"}\n";

  errno = 0;
  out_.write(text.data(), static_cast<std::streamsize>(text.size()));
  out_.close();
  if (!out_) {
    // errno is the failed write's (close flushes, then closes): name a full disk as the
    // other writers do (storage/atomic_file.hpp; the engine depends on no module).
    const int err = errno;
    const bool full = err == ENOSPC || err == EDQUOT || err == EFBIG;
    throw runtime_failure(full ? "no space left on device while writing the trace file (" + std::string(std::strerror(err)) + ")"
                               : "cannot write the trace file" + (err ? ": " + std::string(std::strerror(err)) : std::string()),
                          ErrorLocation{.file = path_});
  }
  std::error_code ec;
  std::filesystem::rename(temp_path_, path_, ec);
  if (ec) {
    throw runtime_failure("cannot rename the trace file into place: " + ec.message(),
                          ErrorLocation{.file = path_});
  }
  committed_ = true;
}

}  // namespace vantage::detail
