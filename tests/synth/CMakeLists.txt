vklabel_add_test(vklabel_synth_tests
  SOURCES synth_test.cpp
  LIBS vklabel::synth vklabel::render vklabel::io vklabel::mesh vklabel::scene nlohmann_json::nlohmann_json)
