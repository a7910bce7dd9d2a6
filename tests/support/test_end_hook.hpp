// Set by fixtures that hold device work; called by the test main after every test case.
#pragma once

namespace volart::test {
extern void (*g_after_test_case)();
}
