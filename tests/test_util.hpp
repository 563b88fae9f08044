// Small helpers shared by the core tests.
#pragma once

#include <string>

#include <gtest/gtest.h>

#include "loopfield/error.hpp"

// Expects `statement` to throw loopfield::Error whose message contains `fragment`.
#define EXPECT_ERROR_WITH(statement, fragment)                                                 \
    do {                                                                                       \
        try {                                                                                  \
            statement;                                                                         \
            ADD_FAILURE() << "expected loopfield::Error containing \"" << (fragment) << "\"";  \
        } catch (const loopfield::Error& e) {                                                  \
            EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos)                 \
                << "message: " << e.what() << "\nexpected to contain: " << (fragment);         \
        }                                                                                      \
    } while (0)
