# acquisition/store: session folders + the SQLite session index, and the raw frame store of a session.
find_package(SQLite3 REQUIRED)
station_library(NAME store
  SOURCES session_store.cpp raw_store.cpp
  PUBLIC_DEPS station::core station::drivers_api
  PRIVATE_DEPS SQLite::SQLite3 nlohmann_json::nlohmann_json)
