# Driver tests: the reusable contract suite (station_driver_contract, an object library so its TEST_Ps are
# always linked), and the tests of drivers/api and drivers/record, contract suite on replay included.
add_library(station_driver_contract OBJECT contract/contract.cpp)
target_include_directories(station_driver_contract PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(station_driver_contract PUBLIC station::drivers_api GTest::gtest)
station_target_settings(station_driver_contract)

station_test(NAME drivers_test LABEL drivers
  SOURCES fixtures.cpp source_test.cpp registry_test.cpp recording_test.cpp contract_replay_test.cpp
  DEPS station::drivers_record station_driver_contract ZLIB::ZLIB)
