"""Text over the IDL's `sequence<char>`: one UTF-8 byte per char (omniORBpy maps the sequence to a Python
str of Latin-1 characters), so that any text goes through and a client's malformed UTF-8 is a clear error."""

from __future__ import annotations


class Malformed(ValueError):
    """Bytes that are not UTF-8."""


def decode(chars: str, what: str = "text") -> str:
    """A CharSeq -> text."""
    try:
        raw = chars.encode("latin-1")
    except UnicodeEncodeError:  # wide characters sent as chars by some client: take them as they are
        return chars
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise Malformed(f"the {what} is not valid UTF-8 (byte 0x{raw[e.start]:02x} at offset {e.start})") from None


def encode(text: str) -> str:
    """Text -> a CharSeq of its UTF-8 bytes."""
    return text.encode("utf-8").decode("latin-1")
