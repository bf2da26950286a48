vklabel_add_test(vklabel_util_tests
  SOURCES thread_pool_test.cpp interrupt_test.cpp
  LIBS vklabel::util vklabel::types)
