"""Mutants of an exercise's solution: the wrong answers no one had to think of.

The answer is what the solution adds to the starter (the lines that differ). Each mutant
changes one thing in it:
- a term dropped: one operand of a `+` or `-` together with its operator, one factor of
  a `*`, the divisor of a `/`;
- a sign flipped: `+` and `-` (and `+=`, `-=`) swapped, a unary minus removed, a comparison
  turned round (`<` and `>`, `<=` and `>=`);
- a constant perturbed: a float x becomes 1.25 x (0.0 becomes 0.1), an integer n becomes n + 1;
- a uniform replaced by the value it holds in the exercise's first configuration, wherever
  the answer (or the call of the function that holds the answer) reads it.

`python -m tests.mutants [id …]` lists them. tests/exercises/test_exercise_mutants.py grades them all.
"""

from __future__ import annotations

import difflib
import re
import sys
from dataclasses import dataclass

from server.exercises.exercise import Exercise, load_exercises

TOKEN = re.compile(
    r"(?P<space>\s+)|(?P<comment>//[^\n]*)"
    r"|(?P<num>(?:\d+\.\d*|\.\d+|\d+)(?:[eE][+-]?\d+)?)"
    r"|(?P<id>[A-Za-z_]\w*)"
    r"|(?P<op>\+\+|--|\+=|-=|\*=|/=|<=|>=|==|!=|&&|\|\||[-+*/<>=!?:;,.()\[\]{}])"
)
TYPES = {"float", "int", "uint", "bool", "vec2", "vec3", "vec4", "ivec2", "ivec3", "ivec4", "mat3", "mat4",
         "highp", "mediump", "lowp", "in", "out", "inout", "const", "uniform"}
FLIPPED = {"+": "-", "-": "+", "+=": "-=", "-=": "+=", "<": ">", ">": "<", "<=": ">=", ">=": "<="}
FUNCTION = re.compile(r"^\w+\s+(\w+)\s*\([^)]*\)\s*\{", re.M)


@dataclass(frozen=True)
class Token:
    kind: str
    text: str
    start: int
    end: int


@dataclass(frozen=True)
class Mutant:
    name: str  # what was changed, e.g. "drop «+ d» (line 24)"
    source: str


def tokens(source: str, start: int, end: int) -> list[Token]:
    found = []
    for match in TOKEN.finditer(source, start, end):
        if match.lastgroup not in ("space", "comment"):
            found.append(Token(match.lastgroup, match.group(), match.start(), match.end()))
    return found


def answer_lines(exercise: Exercise) -> list[int]:
    """The solution's line numbers (0-based) that the starter does not have: the answer."""
    starter = exercise.starter_source().splitlines()
    solution = exercise.solution_source().splitlines()
    matcher = difflib.SequenceMatcher(a=starter, b=solution, autojunk=False)
    lines = [j for tag, _, _, j1, j2 in matcher.get_opcodes() if tag in ("replace", "insert") for j in range(j1, j2)]
    return [j for j in lines if solution[j].strip() and not solution[j].strip().startswith("//")]


class _Expression:
    """Operand spans over a token list: a unit (a literal, a name, a call, a parenthesised
    group, with its member and index accesses) and a term (units joined by * and /)."""

    def __init__(self, toks: list[Token]):
        self.toks = toks
        self.closing = self._pairs()

    def _pairs(self) -> dict[int, int]:
        pairs, stack = {}, []
        for index, token in enumerate(self.toks):
            if token.text in "([":
                stack.append(index)
            elif token.text in ")]" and stack:
                pairs[stack.pop()] = index
        return pairs

    def text(self, index: int) -> str:
        return self.toks[index].text if 0 <= index < len(self.toks) else ""

    def unit(self, index: int) -> int | None:
        """The end (exclusive) of the unit that starts at `index`, or None."""
        if self.text(index) in ("-", "!"):
            index += 1
        if index >= len(self.toks):
            return None
        token = self.toks[index]
        if token.text == "(" and index in self.closing:
            index = self.closing[index] + 1
        elif token.kind in ("num", "id") and token.text not in TYPES - {"float", "int", "vec2", "vec3", "vec4", "mat4"}:
            index += 1
        else:
            return None
        while index < len(self.toks):
            if self.text(index) in ("(", "[") and index in self.closing:
                index = self.closing[index] + 1
            elif self.text(index) == "." and index + 1 < len(self.toks) and self.toks[index + 1].kind == "id":
                index += 2
            else:
                break
        return index

    def term(self, index: int) -> int | None:
        end = self.unit(index)
        while end is not None and self.text(end) in ("*", "/"):
            following = self.unit(end + 1)
            if following is None:
                break
            end = following
        return end

    def binary(self, index: int) -> bool:
        before = self.toks[index - 1] if index > 0 else None
        return before is not None and (before.kind in ("num", "id") or before.text in (")", "]"))

    def starts(self) -> list[int]:
        """Where an operand may begin: after an operator, an opening bracket, a comma, `return`."""
        return [index for index in range(len(self.toks))
                if index == 0 or self.toks[index - 1].kind == "op" and self.toks[index - 1].text not in (")", "]", ".")
                or self.toks[index - 1].text == "return"]


def _replace(source: str, start: int, end: int, text: str) -> str:
    return source[:start] + text + source[end:]


def _line(source: str, offset: int) -> int:
    return source.count("\n", 0, offset) + 1


def _glsl_literal(value) -> str | None:
    """A uniform's value (as gl.getUniform gives it) written as GLSL, or None (a sampler, an array)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(float(value)) if "e" not in repr(value) else f"{value:.9f}"
    if isinstance(value, list) and all(isinstance(v, int | float) for v in value) and len(value) in (2, 3, 4, 9, 16):
        kind = {2: "vec2", 3: "vec3", 4: "vec4", 9: "mat3", 16: "mat4"}[len(value)]
        return f"{kind}({', '.join(f'{float(v):.7g}' if '.' in f'{float(v):.7g}' or 'e' in f'{float(v):.7g}' else f'{float(v):.7g}.0' for v in value)})"
    return None


def mutants(exercise: Exercise, uniform_values: dict | None = None) -> list[Mutant]:
    """Every mutant of the exercise's solution, in source order; `uniform_values` (name →
    value in the first configuration, from the demo contract's shaderUniforms())
    adds the uniform replacements."""
    source = exercise.solution_source()
    offsets = [0]
    for line in source.splitlines(keepends=True):
        offsets.append(offsets[-1] + len(line))
    lines = answer_lines(exercise)
    found: list[Mutant] = []
    seen: set[str] = {source}

    def add(name: str, mutated: str) -> None:
        if mutated not in seen:
            seen.add(mutated)
            found.append(Mutant(name, mutated))

    # The answer's lines, joined into runs of consecutive lines (one expression may span several).
    runs: list[list[int]] = []
    for line in lines:
        if runs and line == runs[-1][-1] + 1:
            runs[-1].append(line)
        else:
            runs.append([line])
    for run in runs:
        toks = tokens(source, offsets[run[0]], offsets[run[-1] + 1])
        expression = _Expression(toks)
        starts = expression.starts()
        for index, token in enumerate(toks):
            where = f"(line {_line(source, token.start)})"
            if token.text in ("+", "-") and expression.binary(index):
                end = expression.term(index + 1)
                if end is not None:
                    dropped = source[token.start:toks[end - 1].end]
                    add(f"drop «{dropped}» {where}", _replace(source, token.start, toks[end - 1].end, ""))
                for start in starts:
                    if expression.term(start) == index and expression.text(start - 1) not in ("*", "/"):
                        dropped = source[toks[start].start:token.end]
                        replacement = "-" if token.text == "-" else ""
                        add(f"drop «{dropped}» {where}", _replace(source, toks[start].start, token.end, replacement))
                        break
            if token.text in ("*", "/") and expression.binary(index):
                end = expression.unit(index + 1)
                if end is not None:
                    dropped = source[token.start:toks[end - 1].end]
                    add(f"drop «{dropped}» {where}", _replace(source, token.start, toks[end - 1].end, ""))
                if token.text == "*":
                    for start in starts:
                        if expression.unit(start) == index:
                            dropped = source[toks[start].start:token.end]
                            add(f"drop «{dropped}» {where}", _replace(source, toks[start].start, token.end, ""))
                            break
            if token.text in FLIPPED and (token.text not in ("+", "-") or expression.binary(index)):
                add(f"«{token.text}» → «{FLIPPED[token.text]}» {where}",
                    _replace(source, token.start, token.end, FLIPPED[token.text]))
            if token.text == "-" and not expression.binary(index):
                add(f"drop the unary «-» {where}", _replace(source, token.start, token.end, ""))
            if token.kind == "num":
                perturbed = _perturbed(token.text)
                add(f"{token.text} → {perturbed} {where}", _replace(source, token.start, token.end, perturbed))
    if uniform_values:
        for name, value in sorted(uniform_values.items()):
            mutated = _with_constant(source, offsets, lines, name, value)
            if mutated is not None:
                add(f"uniform {name} → {_glsl_literal(value)}", mutated)
    return found


def _perturbed(number: str) -> str:
    if re.fullmatch(r"\d+", number):
        return str(int(number) + 1)
    value = float(number)
    return "0.1" if value == 0 else repr(value * 1.25)


def _with_constant(source: str, offsets: list[int], lines: list[int], name: str, value) -> str | None:
    """The solution with the uniform `name` (a struct's field: "material.alpha") read as a
    constant in the answer's lines and in the calls of the function that holds them."""
    literal = _glsl_literal(value)
    if literal is None or "[" in name:
        return None
    # Where the answer reads it: its own lines, whole, and the arguments of the calls of the
    # function that holds it (start, end offsets in the source).
    reading = [(offsets[number], offsets[number + 1]) for number in lines]
    holder = [match for match in FUNCTION.finditer(source) if match.start() <= offsets[lines[0]]]
    if holder:
        call = re.compile(rf"\b{holder[-1].group(1)}\s*\(([^()]*)\)")
        reading += [match.span(1) for match in call.finditer(source) if not FUNCTION.match(source, source.rfind("\n", 0, match.start()) + 1)]
    pattern = re.compile(r"(?<![\w.])" + r"\s*\.\s*".join(map(re.escape, name.split("."))) + r"\b")
    declaration = re.compile(r"\b(?:" + "|".join(sorted(TYPES)) + r")\s+$")
    mutated, changed = source, False
    for start, end in sorted(reading, reverse=True):
        code, _, comment = source[start:end].partition("//")
        pieces, last = [], 0
        for match in pattern.finditer(code):
            if declaration.search(code[:match.start()]):
                continue  # a declaration (a parameter of the same name), not a reading
            pieces.append(code[last:match.start()] + literal)
            last = match.end()
        if pieces:
            changed = True
            rewritten = "".join(pieces) + code[last:] + ("//" + comment if comment else "")
            mutated = mutated[:start] + rewritten + mutated[end:]
    return mutated if changed else None


def main() -> None:
    exercises = load_exercises()
    for exercise_id in sys.argv[1:] or exercises:
        found = mutants(exercises[exercise_id])
        print(f"{exercise_id}: {len(found)} mutants (without the uniforms')")
        for mutant in found:
            print(f"  {mutant.name}")


if __name__ == "__main__":
    main()
