// SHA-256 of the sweep keys against FIPS 180-4's test vectors and against sha256sum.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "app/ContentHash.h"
#include "support/Process.h"

TEST(ContentHash, Fips180TestVectors) {
  using crawlsim::sha256Hex;
  EXPECT_EQ(sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256Hex(std::string(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(ContentHash, FileDigestEqualsSha256sum) {
  // Lengths around the 55/56/64-byte padding boundaries, and a multi-block file.
  const auto path = std::filesystem::temp_directory_path() / "crawlsim_hash_probe.bin";
  for (std::size_t n : {55u, 56u, 63u, 64u, 65u, 200003u}) {
    std::string bytes;
    for (std::size_t i = 0; i < n; ++i) bytes += static_cast<char>((i * 131 + 7) % 256);
    std::ofstream(path, std::ios::binary) << bytes;
    const auto r = crawlsim::test::runShell("sha256sum " + path.string());
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_EQ(crawlsim::sha256File(path.string()), r.output.substr(0, 64)) << n << " bytes";
  }
  EXPECT_EQ(crawlsim::sha256File("/nonexistent/crawlsim"), "");
}
