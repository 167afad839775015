#include <gtest/gtest.h>
TEST(RiCApi, Placeholder) {}
