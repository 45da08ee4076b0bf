// Correspondence as the verbs run it: the report of one result, and every capture of a
// subject corresponded and written (correspond --subject, the demo).
#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "correspond/correspond.h"
#include "correspond/subject.h"
#include "io/subject.h"

namespace facerig::app {

/// Counts per step, residual, times and warnings of one correspondence, as reports hold them.
nlohmann::ordered_json correspond_report(const correspond::CorrespondResult& r);

struct SubjectRun {
  nlohmann::ordered_json report;
  std::vector<std::filesystem::path> written;
  std::vector<correspond::CaptureResult> results;  // in capture order
};

/// Every capture of a subject corresponded and written to OUT/<capture>.<format>, with the
/// report (not written: the caller says where). `method`: track or project (CorrespondOptions).
SubjectRun correspond_subject(const io::Subject& s, const std::string& steps, const std::filesystem::path& out,
                              const std::string& format, bool trust_landmarks, bool quiet,
                              const std::string& method = "track");

}  // namespace facerig::app
