"""A tiny document model (sections of paragraphs, tables, figures, media) rendered to Markdown and to static HTML.

The report is built once as data and rendered twice, so report.md and report.html cannot drift apart. The HTML is
self-contained for images (PNG/GIF/JPEG embedded as data URIs: the file can be mailed or opened anywhere); videos
are referenced next to it (``media/``), since embedding megabytes of MP4 would make the page slow to open.
"""

from __future__ import annotations

import base64
import html
import re
from dataclasses import dataclass, field
from pathlib import Path


@dataclass
class Table:
    title: str
    header: list[str]
    rows: list[list[str]]
    notes: list[str] = field(default_factory=list)
    id: str = ""


@dataclass
class Figure:
    title: str
    path: str
    """Path relative to the report folder."""
    caption: str = ""
    id: str = ""


@dataclass
class Media:
    """Rollout images and videos, grouped under a label each (Fig 8: one group per robot)."""

    title: str
    groups: list[tuple[str, list[str]]]
    """(label, paths relative to the report folder)."""
    caption: str = ""
    id: str = ""


@dataclass
class Section:
    title: str
    blocks: list = field(default_factory=list)
    """Paragraph strings (with `code` spans), Table, Figure, Media, or ("details", summary, [lines])."""


_IMAGE = {".png": "image/png", ".gif": "image/gif", ".jpg": "image/jpeg", ".jpeg": "image/jpeg"}
_VIDEO = {".mp4": "video/mp4", ".webm": "video/webm"}


def is_image(path: str) -> bool:
    return Path(path).suffix.lower() in _IMAGE


def is_video(path: str) -> bool:
    return Path(path).suffix.lower() in _VIDEO


# ---- Markdown ---------------------------------------------------------------------------------------------
def to_markdown(title: str, sections: list[Section]) -> str:
    out = [f"# {title}", ""]
    for section in sections:
        out += [f"## {section.title}", ""]
        for block in section.blocks:
            out += _md_block(block) + [""]
    return "\n".join(out).rstrip() + "\n"


def _md_block(block) -> list[str]:
    if isinstance(block, str):
        return [block]
    if isinstance(block, Table):
        lines = [f"**{block.title}**", "", "| " + " | ".join(block.header) + " |",
                 "|" + "|".join("---" for _ in block.header) + "|"]
        lines += ["| " + " | ".join(c.replace("|", "\\|") for c in row) + " |" for row in block.rows]
        if block.notes:
            lines += [""] + [f"- {n}" for n in block.notes]
        return lines
    if isinstance(block, Figure):
        return [f"**{block.title}**", "", f"![{block.title}]({block.path})", *([""] + [block.caption] if block.caption else [])]
    if isinstance(block, Media):
        lines = [f"**{block.title}**", ""]
        for label, paths in block.groups:
            links = [f"![{label}]({p})" if is_image(p) else f"[{Path(p).name}]({p})" for p in paths]
            lines.append(f"- {label}: " + " ".join(links))
        if block.caption:
            lines += ["", block.caption]
        return lines
    if isinstance(block, tuple) and block[0] == "details":
        return [f"<details><summary>{block[1]}</summary>", "", *[f"- {line}" for line in block[2]], "", "</details>"]
    raise TypeError(f"unknown report block {block!r}")


# ---- HTML -------------------------------------------------------------------------------------------------
_CSS = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1100px; color: #222; line-height: 1.4; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 2em; }
table { border-collapse: collapse; margin: .6em 0; font-size: .92em; }
th, td { border: 1px solid #bbb; padding: .25em .6em; text-align: left; }
th { background: #eef1f5; } tbody tr:nth-child(even) { background: #fafafa; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
figure { margin: 1em 0; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption, .notes { color: #555; font-size: .9em; }
.media-group { display: inline-block; vertical-align: top; margin: 0 1em 1em 0; }
.media-group img, .media-group video { max-height: 240px; display: block; margin-bottom: .3em; }
code { background: #f3f3f3; padding: 0 .2em; }
"""


# Records on <body> how many images decoded once the page has loaded: lets a headless browser check (via its
# dumped DOM) that the figures render, not just that <img> tags exist.
_LOAD_CHECK = ("window.addEventListener('load', function () { var im = document.images, ok = 0;"
               " for (var i = 0; i < im.length; i++) { if (im[i].complete && im[i].naturalWidth > 0) ok++; }"
               " document.body.setAttribute('data-images', im.length);"
               " document.body.setAttribute('data-images-ok', ok); });")


def to_html(title: str, sections: list[Section], root: Path) -> str:
    """HTML for ``sections``; image paths are read from ``root`` (the report folder) and embedded."""
    body = [f"<h1>{html.escape(title)}</h1>"]
    for section in sections:
        body.append(f"<section><h2>{html.escape(section.title)}</h2>")
        body += [_html_block(b, root) for b in section.blocks]
        body.append("</section>")
    return ("<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>"
            f"<title>{html.escape(title)}</title><style>{_CSS}</style></head>\n<body>\n"
            + "\n".join(body) + f"\n<script>{_LOAD_CHECK}</script>\n</body></html>\n")


def _inline(text: str) -> str:
    """Escape, then render `code` and **bold** spans (the only inline markup the report uses)."""
    text = html.escape(text)
    text = re.sub(r"`([^`]+)`", r"<code>\1</code>", text)
    return re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", text)


def _num(cell: str) -> bool:
    return bool(re.match(r"^[−\-+]?\d", cell))


def _html_block(block, root: Path) -> str:
    if isinstance(block, str):
        return f"<p>{_inline(block)}</p>"
    if isinstance(block, Table):
        head = "".join(f"<th>{_inline(h)}</th>" for h in block.header)
        rows = "".join("<tr>" + "".join(f"<td{' class=num' if _num(c) else ''}>{_inline(c)}</td>" for c in row) + "</tr>"
                       for row in block.rows)
        notes = "".join(f"<li>{_inline(n)}</li>" for n in block.notes)
        ident = f" id='{block.id}'" if block.id else ""
        return (f"<div class='table'{ident}><p><strong>{_inline(block.title)}</strong></p>"
                f"<table><thead><tr>{head}</tr></thead><tbody>{rows}</tbody></table>"
                + (f"<ul class='notes'>{notes}</ul>" if notes else "") + "</div>")
    if isinstance(block, Figure):
        ident = f" id='{block.id}'" if block.id else ""
        return (f"<figure{ident}>{_img(block.path, block.title, root)}"
                f"<figcaption><strong>{_inline(block.title)}</strong> {_inline(block.caption)}</figcaption></figure>")
    if isinstance(block, Media):
        ident = f" id='{block.id}'" if block.id else ""
        groups = []
        for label, paths in block.groups:
            items = [_img(p, label, root) if is_image(p) else _video(p) for p in paths]
            groups.append(f"<div class='media-group'>{''.join(items)}<div>{_inline(label)}</div></div>")
        return (f"<figure{ident}>{''.join(groups)}<figcaption><strong>{_inline(block.title)}</strong> "
                f"{_inline(block.caption)}</figcaption></figure>")
    if isinstance(block, tuple) and block[0] == "details":
        items = "".join(f"<li>{_inline(line)}</li>" for line in block[2])
        return f"<details><summary>{_inline(block[1])}</summary><ul>{items}</ul></details>"
    raise TypeError(f"unknown report block {block!r}")


def _img(path: str, alt: str, root: Path) -> str:
    data = base64.b64encode((root / path).read_bytes()).decode()
    mime = _IMAGE[Path(path).suffix.lower()]
    return f"<img alt='{html.escape(alt, quote=True)}' src='data:{mime};base64,{data}'>"


def _video(path: str) -> str:
    mime = _VIDEO[Path(path).suffix.lower()]
    src = html.escape(path, quote=True)
    return f"<video controls muted loop preload='metadata'><source src='{src}' type='{mime}'></video>"
