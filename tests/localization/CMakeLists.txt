wayfinder_test(NAME localization_test
  SOURCES mounted_camera_localizer_test.cc
  LIBS wayfinder::navstack)
# The plan matcher; one case matches against a generated plan (worlds::GeneratePlan).
wayfinder_test(NAME plan_matcher_test
  SOURCES plan_matcher_test.cc
  LIBS wayfinder::navstack wayfinder::worlds opencv_imgproc)
# Mode vo+plan (PlanLocalizer) on a generated building with depth cast from its true walls.
wayfinder_test(NAME plan_localizer_test
  SOURCES plan_localizer_test.cc
  LIBS wayfinder::navstack wayfinder::worlds opencv_imgproc)
# Door signs as landmarks (mode full): the measurement, ranging a plate, the fix and its refusals.
wayfinder_test(NAME sign_landmarks_test
  SOURCES sign_landmarks_test.cc
  LIBS wayfinder::navstack)
