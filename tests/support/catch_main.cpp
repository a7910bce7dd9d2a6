// The one Catch2 main shared by every test executable, and a listener that waits for the device
// after every test case: work left in flight at process exit would run while the OpenCL driver's
// own static objects are being destroyed (PoCL then crashes inside LLVM).
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>

#include "tests/support/test_end_hook.hpp"

namespace volart::test {

void (*g_after_test_case)() = nullptr;

struct DeviceDrainListener : Catch::TestEventListenerBase {
    using TestEventListenerBase::TestEventListenerBase;
    void testCaseEnded(const Catch::TestCaseStats&) override {
        if (g_after_test_case) g_after_test_case();
    }
};

}  // namespace volart::test

using volart::test::DeviceDrainListener;
CATCH_REGISTER_LISTENER(DeviceDrainListener)
