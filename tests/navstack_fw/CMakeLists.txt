wayfinder_test(NAME navstack_fw_test
  SOURCES fajen_warren_test.cc
  LIBS wayfinder::navstack)
