"""The documentation page each packed FMU carries, read as a user of the `.fmu` alone would:
unpacked by FMPy, parsed by Python's own HTML parser, every link followed."""

import html.parser
import pathlib

import pytest
from fmpy import extract, read_model_description


class _Page(html.parser.HTMLParser):
    """The `<code>` texts and link targets of a page, and whether every element closed."""

    VOID = {"meta", "br", "hr", "img"}

    def __init__(self):
        super().__init__()
        self.codes, self.links, self.open, self._in_code = set(), [], [], False

    def handle_starttag(self, tag, attrs):
        if tag == "a":
            self.links.append(dict(attrs)["href"])
        if tag not in self.VOID:
            self.open.append(tag)
        self._in_code = tag == "code"

    def handle_startendtag(self, tag, attrs):
        pass

    def handle_endtag(self, tag):
        assert self.open and self.open[-1] == tag, f"</{tag}> closes {self.open[-1:]}"
        self.open.pop()
        self._in_code = False

    def handle_data(self, data):
        if self._in_code:
            self.codes.add(data)


@pytest.mark.parametrize("which", ["plant_fmu", "controller_fmu"])
def test_the_page_describes_every_variable_and_its_links_resolve(which, request, tmp_path):
    fmu = request.getfixturevalue(which)
    root = pathlib.Path(extract(fmu, unzipdir=str(tmp_path / "fmu")))
    page = root / "documentation" / "index.html"
    text = page.read_text(encoding="utf-8")
    parser = _Page()
    parser.feed(text)
    parser.close()
    assert parser.open == [], "elements left open"
    md = read_model_description(fmu)
    names = {v.name for v in md.modelVariables}
    assert names - parser.codes == set()
    assert f"<h1>{md.modelName}</h1>" in text
    assert parser.links, "the page links its licences"
    for href in parser.links:
        target = page.parent / href
        assert target.is_file(), href
        assert len(target.read_text(encoding="utf-8")) > 1000, href
