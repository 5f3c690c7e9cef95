// Parameters: the URL query is the state. The schema comes from the server
// (server/lessons/catalog.py), so the page and /api/demos can never disagree.

// Query names that belong to the page, not to the demo.
const PAGE_PARAMS = new Set(["lang"]);

const NUMBER = /^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$/;
const INTEGER = /^[-+]?\d+$/;
const TRUE_WORDS = ["1", "true", "on", "yes"];
const FALSE_WORDS = ["0", "false", "off", "no"];

export function defaults(schema) {
  return Object.fromEntries(schema.map((param) => [param.name, param.default]));
}

// Returns the value for a raw string, or throws a reason (a message key and values).
export function coerce(param, raw) {
  const text = String(raw).trim();
  if (param.nullable && (text === "" || text === "auto")) return null;
  if (param.type === "number" || param.type === "int") {
    const pattern = param.type === "int" ? INTEGER : NUMBER;
    if (!pattern.test(text)) throw { key: `reason.${param.type}` };
    const value = Number(text);
    const { min, max } = param.range;
    if (value < min || value > max) throw { key: "reason.range", values: { min, max } };
    return value;
  }
  if (param.type === "choice") {
    const values = param.choices.map((choice) => choice.value);
    if (!values.includes(text)) throw { key: "reason.choice", values: { choices: values.join(", ") } };
    return text;
  }
  if (TRUE_WORDS.includes(text.toLowerCase())) return true;
  if (FALSE_WORDS.includes(text.toLowerCase())) return false;
  throw { key: "reason.bool" };
}

// Never throws: every problem becomes a warning and the default is kept.
export function parseQuery(search, schema, t) {
  const values = defaults(schema);
  const warnings = [];
  const byName = new Map(schema.map((param) => [param.name, param]));
  const seen = new Set();
  for (const [name, raw] of new URLSearchParams(search)) {
    if (PAGE_PARAMS.has(name)) continue;
    const param = byName.get(name);
    if (!param) {
      warnings.push(t("warn.unknown", { name }));
      continue;
    }
    if (seen.has(name)) warnings.push(t("warn.repeated", { name }));
    seen.add(name);
    try {
      values[name] = coerce(param, raw);
    } catch (reason) {
      values[name] = param.default;
      warnings.push(
        t("warn.invalid", { name, value: raw, reason: t(reason.key, reason.values), default: show(param.default, t) }),
      );
    }
  }
  return { values, warnings };
}

// Only what differs from the defaults goes in the URL, so links stay short.
export function toQuery(values, schema, keep = new URLSearchParams()) {
  const query = new URLSearchParams();
  for (const name of PAGE_PARAMS) if (keep.has(name)) query.set(name, keep.get(name));
  for (const param of schema) {
    const value = values[param.name];
    if (value === param.default) continue;
    query.set(param.name, value === null ? "auto" : typeof value === "boolean" ? (value ? "1" : "0") : String(value));
  }
  return query.toString();
}

const show = (value, t) => (value === null ? t("panel.auto") : String(value));
