#!/usr/bin/python3
"""Run unittest files and write a JUnit XML result (for ctest / catkin_test_results).

    run_unittest.py --xml RESULT.xml test_a.py [test_b.py ...]

Prints the usual verbose unittest report and exits non-zero when a test fails or errs.
(catkin_add_nosetests would need python3-nose; this needs only the standard library.)
"""
import argparse
import importlib.util
import os
import sys
import time
import unittest
import xml.etree.ElementTree as ET


class _Result(unittest.TextTestResult):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.cases = []   # (test, seconds, kind, text)
        self._t0 = 0.0

    def startTest(self, test):
        self._t0 = time.monotonic()
        super().startTest(test)

    def _record(self, test, kind, text=''):
        self.cases.append((test, time.monotonic() - self._t0, kind, text))

    def addSuccess(self, test):
        super().addSuccess(test)
        self._record(test, 'ok')

    def addFailure(self, test, err):
        super().addFailure(test, err)
        self._record(test, 'failure', self._exc_info_to_string(err, test))

    def addError(self, test, err):
        super().addError(test, err)
        self._record(test, 'error', self._exc_info_to_string(err, test))

    def addSkip(self, test, reason):
        super().addSkip(test, reason)
        self._record(test, 'skipped', reason)

    def addExpectedFailure(self, test, err):
        super().addExpectedFailure(test, err)
        self._record(test, 'ok')

    def addUnexpectedSuccess(self, test):
        super().addUnexpectedSuccess(test)
        self._record(test, 'failure', 'unexpected success')


def _load(path):
    name = os.path.splitext(os.path.basename(path))[0]
    sys.path.insert(0, os.path.dirname(os.path.abspath(path)))
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return name, unittest.defaultTestLoader.loadTestsFromModule(module)


def _write_xml(path, suite_name, result, seconds):
    root = ET.Element('testsuite', name=suite_name, tests=str(len(result.cases)),
                      failures=str(sum(1 for c in result.cases if c[2] == 'failure')),
                      errors=str(sum(1 for c in result.cases if c[2] == 'error')),
                      skipped=str(sum(1 for c in result.cases if c[2] == 'skipped')),
                      time='%.3f' % seconds)
    for test, secs, kind, text in result.cases:
        cls = '%s.%s' % (type(test).__module__, type(test).__name__)
        method = getattr(test, '_testMethodName', str(test))
        case = ET.SubElement(root, 'testcase', classname=cls, name=method, time='%.3f' % secs)
        if kind in ('failure', 'error'):
            ET.SubElement(case, kind, message=text.strip().splitlines()[-1] if text else kind,
                          type=kind).text = text
        elif kind == 'skipped':
            ET.SubElement(case, 'skipped', message=text)
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    ET.ElementTree(root).write(path, encoding='utf-8', xml_declaration=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--xml', help='JUnit XML result file to write')
    parser.add_argument('files', nargs='+', help='test files')
    args = parser.parse_args()
    suite, names = unittest.TestSuite(), []
    for path in args.files:
        try:
            name, tests = _load(path)
        except Exception:  # report an unimportable file as a failed test, not a crash
            import traceback
            text = traceback.format_exc()
            name = os.path.splitext(os.path.basename(path))[0]

            def test_import(self, text=text):
                self.fail('cannot import the test file:\n' + text)
            tests = type('Import_' + name, (unittest.TestCase,), {'test_import': test_import})(
                'test_import')
        names.append(name)
        suite.addTests([tests] if isinstance(tests, unittest.TestCase) else tests)
    runner = unittest.TextTestRunner(verbosity=2, resultclass=_Result)
    t0 = time.monotonic()
    result = runner.run(suite)
    if args.xml:
        _write_xml(args.xml, '+'.join(names), result, time.monotonic() - t0)
    return 0 if result.wasSuccessful() and result.testsRun > 0 else 1


if __name__ == '__main__':
    sys.exit(main())
