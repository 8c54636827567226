#pragma once
// meta.yaml of a recording folder <-> rovar::RecordingMeta (format documented at the
// top of src/io/meta_yaml.cpp). Loading is strict: an unknown or duplicate key, an
// ill-typed value or a missing/unsupported format_version throws rovar::DataError
// naming the file, line and key. Writing is byte-deterministic (fixed key order, unset
// optionals left out, doubles in shortest round-trip form).

#include <string>

#include "rovar/recording.hpp"

namespace rovar::io {

// Parses meta.yaml text; `file` names it in errors.
RecordingMeta ParseRecordingMeta(const std::string& yaml_text, const std::string& file);
std::string FormatRecordingMeta(const RecordingMeta& meta);

RecordingMeta ReadRecordingMeta(const std::string& path);
void WriteRecordingMeta(const RecordingMeta& meta, const std::string& path);

}  // namespace rovar::io
