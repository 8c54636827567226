target_sources(rovar_core PRIVATE
  error.cpp
  csv.cpp
  recording.cpp
  meta_yaml.cpp
  recording_reader.cpp
  recording_writer.cpp
  tum.cpp
  inspect.cpp
)
