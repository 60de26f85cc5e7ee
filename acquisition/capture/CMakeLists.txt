# acquisition/capture: the capture plan over every device at once (threads, bounded queue, retries, events).
station_library(NAME capture
  SOURCES capture.cpp
  PUBLIC_DEPS station::core station::drivers_api station::store Threads::Threads)
