// Shared by the mocap tests (not part of libcore): the shipped clips, and checks on MotionError.
#pragma once

#include <algorithm>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "body/pose.h"
#include "mocap/bvh.h"
#include "mocap/test_skeleton.h"
#include "util/data_path.h"

#include <check.h>  // last: its macros (fail) clash with the standard headers

namespace mocap::test {

/// The clips shipped in models/motions/cmu, sorted.
inline std::vector<std::string> shippedClips() {
  std::vector<std::string> clips;
  for (const auto& entry : std::filesystem::directory_iterator(dataPath("motions/cmu")))
    if (entry.path().extension() == ".bvh") clips.push_back(entry.path().string());
  std::sort(clips.begin(), clips.end());
  return clips;
}

/// Runs `f`, which must throw MotionError at `line` of `file` with `words` in its message.
inline void expectMotionError(const std::function<void()>& f, const std::string& file, int line,
                              const std::string& words, const char* what_case) {
  try {
    f();
  } catch (const MotionError& e) {
    const std::string message = e.what();
    const std::string prefix = line > 0 ? file + ":" + std::to_string(line) + ": " : file + ": ";
    ck_assert_msg(e.line() == line && e.file() == file, "%s: expected %s line %d, got %s line %d (%s)", what_case,
                  file.c_str(), line, e.file().c_str(), e.line(), message.c_str());
    ck_assert_msg(message.rfind(prefix, 0) == 0, "%s: message '%s' does not start with '%s'", what_case,
                  message.c_str(), prefix.c_str());
    ck_assert_msg(message.find(words) != std::string::npos, "%s: message '%s' does not say '%s'", what_case,
                  message.c_str(), words.c_str());
    return;
  } catch (const std::exception& e) {
    ck_abort_msg("%s: expected MotionError, got another exception: %s", what_case, e.what());
  }
  ck_abort_msg("%s: no error", what_case);
}

}  // namespace mocap::test
