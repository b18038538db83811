"""The Markdown documents hold together: no section twice, no dead link, no headless table."""

import os
import re

import pytest

from helpers.paths import REPO

DOCUMENTS = sorted(
    [os.path.join(REPO, 'README.md'), os.path.join(REPO, 'benchmarks', 'README.md')]
    + [os.path.join(REPO, 'docs', name) for name in os.listdir(os.path.join(REPO, 'docs'))
       if name.endswith('.md')])
HEADING = re.compile(r'^(#{1,6}) (.+?)\s*$')
LINK = re.compile(r'!?\[[^\]]*\]\(([^)\s]+)\)')
DELIMITER_ROW = re.compile(r'^\|(\s*:?-+:?\s*\|)+\s*$')


def _lines_outside_code(path: str) -> list:
    with open(path, encoding='utf-8') as stream:
        lines, fenced = [], False
        for line in stream.read().split('\n'):
            if line.startswith('```'):
                fenced = not fenced
            elif not fenced and not line.startswith('    '):
                lines.append(line)
        return lines


def _headings(path: str) -> list:
    return [match.group(2) for match in map(HEADING.match, _lines_outside_code(path)) if match]


def _anchor(heading: str) -> str:
    """Return GitHub's anchor of a heading: lower case, punctuation dropped, spaces to '-'."""
    return re.sub(r'[^\w\- ]', '', heading.lower()).replace(' ', '-')


@pytest.mark.parametrize('path', DOCUMENTS, ids=lambda path: os.path.relpath(path, REPO))
def test_no_section_heading_appears_twice_in_a_document(path):
    headings = _headings(path)
    repeated = sorted({heading for heading in headings if headings.count(heading) > 1})
    assert not repeated, f'{os.path.relpath(path, REPO)} repeats sections: {repeated}'


@pytest.mark.parametrize('path', DOCUMENTS, ids=lambda path: os.path.relpath(path, REPO))
def test_every_relative_link_and_anchor_points_at_something_that_exists(path):
    folder, broken = os.path.dirname(path), []
    for line in _lines_outside_code(path):
        for target in LINK.findall(line):
            if re.match(r'^[a-z]+:', target):
                continue
            file_part, _, anchor = target.partition('#')
            linked = os.path.normpath(os.path.join(folder, file_part)) if file_part else path
            if not os.path.exists(linked):
                broken.append(target)
            elif anchor and linked.endswith('.md') and \
                    anchor not in map(_anchor, _headings(linked)):
                broken.append(target)
    assert not broken, f'{os.path.relpath(path, REPO)} links to nothing: {broken}'


@pytest.mark.parametrize('path', DOCUMENTS, ids=lambda path: os.path.relpath(path, REPO))
def test_every_table_is_one_header_row_its_delimiter_row_and_body_rows(path):
    broken, table = [], []
    for line in _lines_outside_code(path) + ['']:
        if line.startswith('|'):
            table.append(line)
            continue
        if table and (len(table) < 2 or not DELIMITER_ROW.match(table[1])
                      or any(DELIMITER_ROW.match(row) for row in table[2:])
                      or DELIMITER_ROW.match(table[0])):
            broken.append(table[0][:80])
        table = []
    assert not broken, f'{os.path.relpath(path, REPO)} has tables without a header: {broken}'
