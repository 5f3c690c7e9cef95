// ESLint over the site's own JavaScript (web/js/, ES modules in the browser): the
// recommended rules. scripts/test.sh runs it before the tests.
import js from "@eslint/js";
import globals from "globals";

export default [
  { files: ["web/js/**/*.js"], ...js.configs.recommended },
  {
    files: ["web/js/**/*.js"],
    languageOptions: { ecmaVersion: 2024, sourceType: "module", globals: { ...globals.browser } },
  },
];
