"""What a student types as who they are: the university ID as it is compared and stored,
and the characters no ID or name may hold.

An ID is compared in one form, NFKC-normalised, stripped and case-folded (Unicode's
NFKC_Casefold, near enough), so that `VICTIM02`, `victim02` and `ｖｉｃｔｉｍ０２` are one
student; in that form it must be plain ASCII (letters, digits, `.`, `_`, `-`, `@`), as
university IDs are, so that no letter of another script (a dotless ı, a Cyrillic а) makes
a look-alike. Control and format characters (Unicode's categories Cc and Cf: a zero-width space,
a right-to-left override, NUL, a terminal's escape), the other invisible ones (surrogates,
private use, unassigned) and the line and paragraph separators are refused in IDs, names
and emails: they make two different texts look the same, or reach the CSV and the
instructor's terminal as commands.
"""

from __future__ import annotations

import re
import unicodedata

INVISIBLE_CATEGORIES = frozenset({"Cc", "Cf", "Cs", "Co", "Cn", "Zl", "Zp"})
PLAIN_ID = re.compile(r"[a-z0-9._@-]+")


def compared_id(typed: str) -> str:
    """The ID as it is compared and stored."""
    folded = unicodedata.normalize("NFKC", typed).casefold()
    return unicodedata.normalize("NFKC", folded).strip()


def is_plain_id(compared: str) -> bool:
    return PLAIN_ID.fullmatch(compared) is not None


def shown_text(typed: str) -> str:
    """A name as it is stored: composed (NFC), so that one name is one string, and stripped."""
    return unicodedata.normalize("NFC", typed).strip()


def has_invisible(text: str) -> bool:
    return any(unicodedata.category(character) in INVISIBLE_CATEGORIES for character in text)


def without_invisible(text: str) -> str:
    """The text with those characters taken out (for records kept from before they were refused)."""
    return "".join(character for character in text if unicodedata.category(character) not in INVISIBLE_CATEGORIES)
