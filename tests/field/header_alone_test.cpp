// Each public header of the field module compiles alone (it includes what it needs).
#include "loopfield/asset.hpp"
#include "loopfield/codec.hpp"
#include "loopfield/field.hpp"

#include <gtest/gtest.h>

TEST(FieldHeaders, CompileAlone) { EXPECT_EQ(loopfield::asset::format_major, 1); }
