"""An open exercise's answer beyond literal lines: the same expression with other names,
other spaces or its product turned round is the same answer (tests/exercises/test_secrecy.py).

- Code becomes tokens, without comments or whitespace, cut into statements at `;`, `{`
  and `}`: a run never crosses one.
- A product of two operands, `a * b` or `b * a`, is put in one order.
- Names are renamed in order of appearance within a run: `a.b * a` and `x.y * x` are one
  run, `a.b * c` another. GLSL's own words (keywords, types, built-in functions and
  variables) and swizzles (`.xyz`) stay as they are.
- The answer is what a token diff finds the solution adds to the starter; a run counts
  only if it holds some of that. A call the starter already makes, whole, stands as one
  name: `phong(n, L, …) * a` is `c * a` with another name.
- A run's length counts what carries meaning: GLSL's words, operators, numbers and
  swizzles, and a name each time it comes back. Brackets, commas, dots and a name's first
  appearance do not count: `f(a, b)` and `a.b` are in every shader, and in prose.
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Iterable

TOKEN = re.compile(r"[A-Za-z_]\w*|\d+\.\d*(?:[eE][+-]?\d+)?|\.\d+|\d+|[-+*/=!<>]=|&&|\|\||\+\+|--|\S")
COMMENT = re.compile(r"//[^\n]*|/\*.*?\*/", re.S)
NAME = "·"
BOUNDARIES = {";", "{", "}"}
UNCOUNTED = {"(", ")", "[", "]", ",", "."}
SWIZZLE = re.compile(r"[xyzw]{1,4}|[rgba]{1,4}|[stpq]{1,4}")
GLSL_OWN = set("""
attribute const uniform varying layout centroid flat smooth break continue do for while switch case default
if else in out inout float int void bool true false invariant discard return mat2 mat3 mat4 mat2x2 mat2x3
mat2x4 mat3x2 mat3x3 mat3x4 mat4x2 mat4x3 mat4x4 vec2 vec3 vec4 ivec2 ivec3 ivec4 bvec2 bvec3 bvec4 uint
uvec2 uvec3 uvec4 lowp mediump highp precision sampler2D sampler3D samplerCube sampler2DShadow struct
radians degrees sin cos tan asin acos atan pow exp log exp2 log2 sqrt inversesqrt abs sign floor trunc round
ceil fract mod min max clamp mix step smoothstep isnan isinf length distance dot cross normalize faceforward
reflect refract matrixCompMult outerProduct transpose determinant inverse lessThan lessThanEqual greaterThan
greaterThanEqual equal notEqual any all not texture textureProj textureLod textureOffset texelFetch
textureSize dFdx dFdy fwidth gl_FragCoord gl_FrontFacing gl_Position gl_FragDepth gl_VertexID gl_PointCoord
""".split())
# What may stand before an operand of a product that is not part of a longer chain.
OPERAND_AFTER = {"(", ",", "=", "+", "-", "+=", "-=", "return", "?", ":", "<", ">", "<=", ">=", "==", "!="}

Statement = tuple[str, ...]


def is_name(token: str) -> bool:
    return token[0].isalpha() or token[0] == "_"


def renamed(tokens: Statement, at: int) -> bool:
    """Whether the token at `at` is one of the code's own names (a swizzle is GLSL's)."""
    token = tokens[at]
    if not is_name(token) or token in GLSL_OWN:
        return False
    return not (at > 0 and tokens[at - 1] == "." and SWIZZLE.fullmatch(token))


def canonical(tokens: Statement) -> Statement:
    names: dict[str, int] = {}
    return tuple(f"{NAME}{names.setdefault(token, len(names))}" if renamed(tokens, at) else token
                 for at, token in enumerate(tokens))


def skeleton(tokens: Statement) -> Statement:
    return tuple(NAME if renamed(tokens, at) else token for at, token in enumerate(tokens))


def _group_end(tokens: list[str], start: int) -> int | None:
    depth = 0
    for at in range(start, len(tokens)):
        depth += (tokens[at] in "([") - (tokens[at] in ")]")
        if depth == 0:
            return at + 1
    return None


def _operand_end(tokens: list[str], start: int) -> int | None:
    """Where the operand starting at `start` ends: a name, number or bracketed group,
    with its calls, indices and fields."""
    if start >= len(tokens):
        return None
    token = tokens[start]
    end = _group_end(tokens, start) if token == "(" else start + 1 if is_name(token) or token[0] in "0123456789." else None
    while end is not None and end < len(tokens):
        if tokens[end] == "[" or tokens[end] == "(" and is_name(tokens[end - 1]):
            end = _group_end(tokens, end)
        elif tokens[end] == "." and end + 1 < len(tokens) and is_name(tokens[end + 1]):
            end += 2
        else:
            break
    return end


def _order(operand: list[str]) -> tuple:
    """Smaller first, a call or a group counting as one; then by shape."""
    size, at = 0, 0
    while at < len(operand):
        at = (_group_end(operand, at) or len(operand)) if operand[at] in "([" else at + 1
        size += 1
    return size, skeleton(tuple(operand))


def commuted(tokens: list[str]) -> list[str]:
    tokens = list(tokens)
    for start in range(len(tokens)):
        if start and tokens[start - 1] not in OPERAND_AFTER:
            continue
        star = _operand_end(tokens, start)
        if star is None or star >= len(tokens) or tokens[star] != "*":
            continue
        end = _operand_end(tokens, star + 1)
        if end is None or end < len(tokens) and tokens[end] in ("*", "/", ".", "["):
            continue
        left, right = tokens[start:star], tokens[star + 1:end]
        if _order(right) < _order(left):
            tokens[start:end] = [*right, "*", *left]
    return tokens


def statements(text: str, code: bool = True) -> list[Statement]:
    """A text's statements; `code` drops comments first (a served text, its whitespace
    already run together, keeps them: they are prose like the page around them)."""
    tokens = commuted(TOKEN.findall(COMMENT.sub(" ", text) if code else text))
    found, current = [], []
    for token in [*tokens, ";"]:
        if token in BOUNDARIES:
            if current:
                found.append(tuple(current))
            current = []
        else:
            current.append(token)
    return found


def answer(solution: str, starter: str) -> list[tuple[Statement, tuple[bool, ...]]]:
    """The solution's statements that hold what it adds to the starter, each token marked
    with whether it is added."""
    given, wanted = commuted(TOKEN.findall(COMMENT.sub(" ", starter))), commuted(TOKEN.findall(COMMENT.sub(" ", solution)))
    added = [False] * len(wanted)
    for kind, _, _, first, last in difflib.SequenceMatcher(None, given, wanted, autojunk=False).get_opcodes():
        if kind in ("insert", "replace"):
            added[first:last] = [True] * (last - first)
    wanted, added = _given_calls_as_names(wanted, added)
    marked, current = [], ([], [])
    for token, new in [*zip(wanted, added), (";", False)]:
        if token in BOUNDARIES:
            if any(current[1]):
                marked.append((tuple(current[0]), tuple(current[1])))
            current = ([], [])
        else:
            current[0].append(token)
            current[1].append(new)
    return marked


def _given_calls_as_names(tokens: list[str], added: list[bool]) -> tuple[list[str], list[bool]]:
    """A call the starter already makes, whole (`phong(n, L, …)`), becomes one name: it is
    the question's, and the answer may do with it what another text does with a variable."""
    calls, marks, at = [], [], 0
    while at < len(tokens):
        end = _group_end(tokens, at + 1) if is_name(tokens[at]) and tokens[at + 1:at + 2] == ["("] else None
        if end is not None and not any(added[at:end]):
            calls.append(f"{tokens[at]}(…)")
            marks.append(False)
            at = end
        else:
            calls.append(tokens[at])
            marks.append(added[at])
            at += 1
    return calls, marks


def counted(run: Statement) -> int:
    """GLSL's words, operators, numbers and swizzles, and a name each time it comes back:
    its first appearance says only that some name stands there."""
    seen: set[str] = set()
    count = 0
    for token in canonical(run):
        if token.startswith(NAME):
            count += token in seen
            seen.add(token)
        else:
            count += token not in UNCOUNTED
    return count


def longest_shared_run(answers: list[tuple[Statement, tuple[bool, ...]]], texts: Iterable[Statement]) -> Statement:
    """The run of the texts' statements that is, renamed, a run of an answer statement
    holding some of what the answer adds, and counts most. A trie of the answers'
    skeletons first finds how far each position could match; only there are windows
    renamed and compared."""
    trie: dict = {}
    for tokens, _ in answers:
        shape = skeleton(tokens)
        for start in range(len(shape)):
            node = trie
            for token in shape[start:]:
                node = node.setdefault(token, {})
    candidates = []
    for tokens in texts:
        shape = skeleton(tokens)
        for start in range(len(shape)):
            node, length = trie, 0
            while start + length < len(shape) and shape[start + length] in node:
                node = node[shape[start + length]]
                length += 1
            if length:
                candidates.append((tokens, start, length))
    best: Statement = ()
    width = 1
    while candidates:
        windows = {canonical(tokens[at:at + width]) for tokens, added in answers
                   for at in range(len(tokens) - width + 1) if any(added[at:at + width])}
        for tokens, start, _ in candidates:
            run = tokens[start:start + width]
            if counted(run) > counted(best) and canonical(run) in windows:
                best = run
        width += 1
        candidates = [candidate for candidate in candidates if candidate[2] >= width]
    return best
