wayfinder_test(NAME navstack_guidance_test
  SOURCES guidance_test.cc guided_pass_test.cc
  LIBS wayfinder::navstack)
