// The GLSL editor of the exercise pages: CodeMirror 6, bundled by esbuild (scripts/setup.sh)
// into one module served at /vendor/editor/codemirror.mjs, so that the pages themselves
// stay unbundled. This file is the bundle's only entry; the pages see just createGlslEditor.
import { minimalSetup } from "codemirror";
import { indentWithTab } from "@codemirror/commands";
import { cpp } from "@codemirror/lang-cpp";
import { bracketMatching, highlightingFor, indentOnInput, syntaxTree } from "@codemirror/language";
import { lintGutter, lintKeymap, setDiagnostics } from "@codemirror/lint";
import { RangeSetBuilder } from "@codemirror/state";
import { Decoration, EditorView, ViewPlugin, keymap, lineNumbers } from "@codemirror/view";
import { tags } from "@lezer/highlight";

// GLSL's own words, which the C++ grammar reads as plain identifiers: they get the
// colour of the C++ words they stand beside (a qualifier like `const`, a type like `float`).
const GLSL_QUALIFIERS = "attribute centroid flat highp in inout invariant layout lowp mediump out precision smooth uniform varying";
const GLSL_TYPES = "uint bvec2 bvec3 bvec4 ivec2 ivec3 ivec4 uvec2 uvec3 uvec4 vec2 vec3 vec4 mat2 mat3 mat4 "
  + "mat2x2 mat2x3 mat2x4 mat3x2 mat3x3 mat3x4 mat4x2 mat4x3 mat4x4 sampler2D sampler3D samplerCube "
  + "sampler2DShadow samplerCubeShadow sampler2DArray sampler2DArrayShadow isampler2D isampler3D "
  + "isamplerCube isampler2DArray usampler2D usampler3D usamplerCube usampler2DArray";
const GLSL_TAGS = new Map([
  ...GLSL_QUALIFIERS.split(" ").map((word) => [word, tags.modifier]),
  ...GLSL_TYPES.split(" ").map((word) => [word, tags.standard(tags.typeName)]),
]);

function glslWordMarks(view) {
  const builder = new RangeSetBuilder();
  const tree = syntaxTree(view.state);
  for (const { from, to } of view.visibleRanges) {
    tree.iterate({
      from,
      to,
      enter(node) {
        if (node.name !== "Identifier" && node.name !== "TypeIdentifier") return;
        // Where the grammar recovers from GLSL's syntax, an identifier takes the blanks after it.
        const [word] = /^\w*/.exec(view.state.sliceDoc(node.from, node.to));
        const tag = GLSL_TAGS.get(word);
        const className = tag && highlightingFor(view.state, [tag]);
        if (className) builder.add(node.from, node.from + word.length, Decoration.mark({ class: className }));
      },
    });
  }
  return builder.finish();
}

const glslWords = ViewPlugin.fromClass(
  class {
    constructor(view) {
      this.decorations = glslWordMarks(view);
    }

    update(update) {
      // The tree may grow without a document change (the parser works in slices).
      if (update.docChanged || update.viewportChanged || syntaxTree(update.startState) !== syntaxTree(update.state)) {
        this.decorations = glslWordMarks(update.view);
      }
    }
  },
  { decorations: (plugin) => plugin.decorations },
);

// createGlslEditor(parent, { doc, label, onChange(text) }): onChange runs on every
// document change, typed or by setText (the page debounces). Tab indents; Escape then
// Tab (or Ctrl-M) leaves the editor, CodeMirror's tab focus mode for keyboard users.
export function createGlslEditor(parent, { doc = "", label, onChange = () => {} } = {}) {
  const view = new EditorView({
    parent,
    doc,
    extensions: [
      minimalSetup,
      lineNumbers(),
      lintGutter(),
      bracketMatching(),
      indentOnInput(),
      cpp(),
      glslWords,
      keymap.of([indentWithTab, ...lintKeymap]),
      EditorView.contentAttributes.of({ "aria-label": label }),
      EditorView.updateListener.of((update) => {
        if (update.docChanged) onChange(update.state.doc.toString());
      }),
    ],
  });

  return {
    view,
    text: () => view.state.doc.toString(),
    setText(text) {
      view.dispatch({ changes: { from: 0, to: view.state.doc.length, insert: text } });
    },
    // [{ line, message }] with 1-based lines (a line past the end marks the last one);
    // each marks its line from the first non-blank character, and the gutter.
    setErrors(errors) {
      const { doc: current } = view.state;
      const diagnostics = errors.map(({ line, message }) => {
        const { from, to, text } = current.line(Math.min(Math.max(1, line), current.lines));
        return { from: from + /^\s*/.exec(text)[0].length, to, severity: "error", message };
      });
      view.dispatch(setDiagnostics(view.state, diagnostics));
    },
    focus: () => view.focus(),
  };
}
