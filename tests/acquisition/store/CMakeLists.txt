station_test(NAME store_test LABEL acquisition
  SOURCES session_store_test.cpp raw_store_test.cpp
  DEPS station::store)
