"""A pass/fail counter shared by the output checks."""
import sys


class Checks:
    def __init__(self):
        self.passed = 0
        self.failed = 0

    def __call__(self, name, cond):
        if cond:
            self.passed += 1
        else:
            self.failed += 1
            print("FAIL:", name)

    def finish(self):
        print(f"{self.passed} passed, {self.failed} failed")
        sys.exit(1 if self.failed else 0)
