// Tests of apps/jobs.hpp: child runs, at most as many threads busy as allowed, statuses.

#include <algorithm>
#include <chrono>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

#include "apps/jobs.hpp"
#include "tests/apps/cli_helpers.hpp"

using namespace gbm::test;

namespace {

/// A stand-in for `gbm run`: `fake run SCENE --out FOLDER --threads T` writes its start and end
/// times (ns) and its thread count into FOLDER/trace and exits with the code in FOLDER/code.
fs::path fake_gbm(const TempDir& dir) {
  const fs::path exe = dir.path / "fake-gbm";
  write_file(exe,
             "#!/bin/sh\n"
             "echo \"$(date +%s%N) $6\" > \"$4/trace\"\n"
             "sleep 0.3\n"
             "echo \"$(date +%s%N)\" >> \"$4/trace\"\n"
             "exit $(cat \"$4/code\")\n");
  fs::permissions(exe, fs::perms::owner_all);
  return exe;
}

}  // namespace

TEST_CASE("run_jobs keeps at most the allowed threads busy and reports every status",
          "[apps][fast]") {
  TempDir dir;
  const fs::path exe = fake_gbm(dir);
  std::vector<gbm::apps::RunJob> jobs;
  const std::vector<int> codes{0, 3, 0, 0, 0};
  const std::vector<int> threads{1, 1, 2, 1, 1};
  for (std::size_t i = 0; i < codes.size(); ++i) {
    const fs::path f = dir.path / std::to_string(i);
    fs::create_directories(f);
    write_file(f / "code", std::to_string(codes[i]) + "\n");
    jobs.push_back({f, threads[i], {}});
  }
  std::vector<int> status(codes.size(), -1);
  std::vector<std::size_t> order;
  gbm::apps::run_jobs(exe.string(), jobs, 2, [&](std::size_t k, int s, double seconds) {
    status[k] = s;
    order.push_back(k);
    CHECK(seconds > 0.2);
  });
  REQUIRE(order.size() == codes.size());
  for (std::size_t i = 0; i < codes.size(); ++i) {
    INFO("job " << i);
    CHECK(gbm::apps::succeeded(status[i]) == (codes[i] == 0));
    CHECK(gbm::apps::status_text(status[i]) == "exit " + std::to_string(codes[i]));
    // The thread count was passed on.
    std::ifstream in(dir.path / std::to_string(i) / "trace");
    long long start = 0, end = 0;
    int t = 0;
    in >> start >> t >> end;
    CHECK(t == threads[i]);
  }
  // At every start, the threads of the runs then running are at most 2.
  struct Span {
    long long start, end;
    int threads;
  };
  std::vector<Span> spans;
  for (std::size_t i = 0; i < codes.size(); ++i) {
    std::ifstream in(dir.path / std::to_string(i) / "trace");
    Span s{};
    in >> s.start >> s.threads >> s.end;
    spans.push_back(s);
  }
  for (const Span& a : spans) {
    int busy = 0;
    for (const Span& b : spans)
      if (b.start <= a.start && a.start < b.end) busy += b.threads;
    CHECK(busy <= 2);
  }
}

TEST_CASE("run_jobs runs a job wider than the threads alone rather than never", "[apps][fast]") {
  TempDir dir;
  const fs::path exe = fake_gbm(dir);
  const fs::path f = dir.path / "wide";
  fs::create_directories(f);
  write_file(f / "code", "0\n");
  int calls = 0;
  gbm::apps::run_jobs(exe.string(), {{f, 4, {}}}, 2, [&](std::size_t, int s, double) {
    ++calls;
    CHECK(gbm::apps::succeeded(s));
  });
  CHECK(calls == 1);
}

TEST_CASE("spawn refuses an executable that does not exist", "[apps][fast]") {
  TempDir dir;
  // posix_spawn reports a missing file either at once or as the child's exit 127.
  try {
    const int s = gbm::apps::wait_for(
        gbm::apps::spawn((dir.path / "no-such-gbm").string(), {}, dir.path / "log"));
    CHECK_FALSE(gbm::apps::succeeded(s));
  } catch (const std::runtime_error& e) {
    CHECK(std::string(e.what()).find("cannot start") != std::string::npos);
  }
}
