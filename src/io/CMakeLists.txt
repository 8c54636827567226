target_sources(rovar_core PRIVATE
  error.cpp
  csv.cpp
  recording.cpp
  meta_yaml.cpp
  recording_reader.cpp
  recording_writer.cpp
  tum.cpp
  inspect.cpp
  table.cpp
  import_common.cpp
  import_rcv.cpp
  import_lias.cpp
  import_cucudasluv.cpp
)
