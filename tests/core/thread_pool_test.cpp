// The persistent pool behind the bake's, the encoder's and Field's parallel loops.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <numeric>
#include <stdexcept>
#include <thread>
#include <vector>

#include "parallel.hpp"

using loopfield::detail::ThreadPool;

TEST(ThreadPool, ForEachVisitsEveryIndexOnceLoopAfterLoop) {
    ThreadPool pool(4);
    EXPECT_EQ(pool.threads(), 4);
    std::vector<std::atomic<int>> visits(1000);
    for (int loop = 0; loop < 200; ++loop) pool.for_each(visits.size(), [&](std::size_t i) { ++visits[i]; });
    for (const std::atomic<int>& v : visits) ASSERT_EQ(v.load(), 200);
}

TEST(ThreadPool, ForChunksCoverTheRangeInDisjointOrderedChunks) {
    for (const std::size_t count : {0u, 1u, 3u, 1001u}) {
        ThreadPool pool(3);
        std::vector<int> owner(count, -1);
        std::atomic<int> chunks{0};
        pool.for_chunks(count, [&](std::size_t begin, std::size_t end) {
            const int c = chunks++;
            for (std::size_t i = begin; i < end; ++i) {
                EXPECT_EQ(owner[i], -1) << "index " << i << " in two chunks";
                owner[i] = c;
            }
        });
        for (std::size_t i = 0; i < count; ++i) EXPECT_GE(owner[i], 0) << "index " << i << " in no chunk";
        EXPECT_LE(chunks.load(), 3);
    }
}

TEST(ThreadPool, RethrowsTheFirstErrorAndStartsNoItemAfterIt) {
    ThreadPool pool(2);
    std::atomic<int> started{0};
    std::atomic<bool> thrown{false};
    // Items after 10 wait until it has thrown, then take 100 us each, so the loop must stop within
    // 10 s of the error however the threads are scheduled (quick items could all be taken during
    // the first throw of a process, which can take a millisecond).
    EXPECT_THROW(pool.for_each(100000, [&](std::size_t i) {
        ++started;
        if (i == 10) {
            thrown = true;
            throw std::runtime_error("item 10");
        }
        if (i < 10) return;
        while (!thrown) std::this_thread::yield();
        std::this_thread::sleep_for(std::chrono::microseconds(100));
    }), std::runtime_error);
    EXPECT_LT(started.load(), 100000);
    // The pool still works after an error.
    std::atomic<int> sum{0};
    pool.for_each(100, [&](std::size_t i) { sum += int(i); });
    EXPECT_EQ(sum.load(), 4950);
}

TEST(ThreadPool, ALoopInsideALoopRunsOnItsCallerWithTheSameResult) {
    ThreadPool pool(3);
    std::vector<std::atomic<long>> sums(8);
    pool.for_each(sums.size(), [&](std::size_t row) {
        pool.for_each(100, [&](std::size_t i) { sums[row] += long(i * (row + 1)); });
    });
    for (std::size_t row = 0; row < sums.size(); ++row) EXPECT_EQ(sums[row].load(), 4950L * long(row + 1));
}

TEST(ThreadPool, TwoCallersAtOnceBothFinishEveryItem) {
    ThreadPool pool(2);
    std::vector<long> totals(2, 0);
    std::vector<std::thread> callers;
    for (int c = 0; c < 2; ++c)
        callers.emplace_back([&, c] {
            for (int loop = 0; loop < 100; ++loop) {
                std::atomic<long> sum{0};
                pool.for_each(1000, [&](std::size_t i) { sum += long(i); });
                totals[std::size_t(c)] += sum.load();
            }
        });
    for (std::thread& t : callers) t.join();
    EXPECT_EQ(totals[0], 100L * 499500L);
    EXPECT_EQ(totals[1], 100L * 499500L);
}

TEST(ThreadPool, OneThreadRunsOnTheCaller) {
    ThreadPool pool(1);
    EXPECT_EQ(pool.threads(), 1);
    const std::thread::id caller = std::this_thread::get_id();
    pool.for_each(10, [&](std::size_t) { EXPECT_EQ(std::this_thread::get_id(), caller); });
}
