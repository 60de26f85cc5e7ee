# drivers: the source interface (api), record/replay (record). Real adapters add themselves here later.
add_subdirectory(api)
add_subdirectory(record)
