station_test(NAME refine_test LABEL fitting
  SOURCES refine_test.cpp undo_folds_test.cpp bust_row_test.cpp
  DEPS station::refine)
