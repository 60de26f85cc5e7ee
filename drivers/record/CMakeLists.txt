# drivers/record: recording files, the recording decorator and the replay source.
station_library(NAME drivers_record
  SOURCES recording_file.cpp recording_source.cpp replay_source.cpp
  PUBLIC_DEPS station::drivers_api
  PRIVATE_DEPS ZLIB::ZLIB)
