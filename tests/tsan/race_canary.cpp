// Run only by the ThreadSanitizer build: a deliberate data race in a parallelFor body, which the
// run must report. It proves that the tsan stage can fail, that is, that kernels' bodies really run
// concurrently there and that tests/tsan.supp does not hide races in kage's own code.
#include "core/parallel.h"

#include <atomic>
#include <cstdio>

int main()
{
    long sum = 0;
    std::atomic<int> started{0};
    kage::parallelFor(0, 64, [&](int i) {
        if (i < 2) {
            // The first two rows go to two threads; each waits for the other, so their writes
            // below overlap whatever the scheduling.
            ++started;
            while (started.load() < 2) {
            }
        }
        sum += i;  // the race
    });
    std::printf("%ld\n", sum);
}
