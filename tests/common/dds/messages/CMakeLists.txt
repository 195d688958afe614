dptune_add_test(dds_messages_codec_test SOURCES codec_test.cpp
  LIBS dptune::dds_messages GTest::gmock)
