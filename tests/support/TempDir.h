#pragma once
// A fresh folder for one GoogleTest test, named after the test, removed when the test ends.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace bdem::test {

struct TempDir {
    std::filesystem::path root;
    explicit TempDir(const std::string& prefix) {
        root = std::filesystem::temp_directory_path() /
               (prefix + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
        std::filesystem::remove_all(root);
        std::filesystem::create_directories(root);
    }
    ~TempDir() { std::filesystem::remove_all(root); }
};

} // namespace bdem::test
