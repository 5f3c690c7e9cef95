import { coerce } from "./params.js";

const GROUPS = ["technique", "mistakes", "view"];

// Builds the controls from the schema; every change goes through onChange(partial),
// the same path as demo.set(), so the panel, the URL and the canvas agree.
export function buildPanel(form, schema, lang, t, onChange, onReset) {
  const controls = new Map();
  for (const group of GROUPS) {
    const params = schema.filter((param) => param.group === group);
    if (params.length === 0) continue;
    const fieldset = document.createElement("fieldset");
    fieldset.className = `group-${group}`;
    const legend = document.createElement("legend");
    legend.textContent = t(`panel.${group}`);
    fieldset.append(legend);
    for (const param of params) {
      const { row, read, write } = control(param, lang, t);
      row.addEventListener("input", () => {
        try {
          onChange({ [param.name]: coerce(param, read()) });
        } catch {
          // A half-typed number: wait for the rest of it.
        }
      });
      controls.set(param.name, { write, input: row.querySelector("input, select") });
      fieldset.append(row);
    }
    form.append(fieldset);
  }
  const actions = document.createElement("div");
  actions.className = "panel-actions";
  const reset = document.createElement("button");
  reset.type = "button";
  reset.name = "reset";
  reset.textContent = t("panel.reset");
  reset.addEventListener("click", onReset);
  const link = document.createElement("a");
  link.className = "state-link";
  link.textContent = t("panel.link");
  actions.append(reset, link);
  form.append(actions);
  form.addEventListener("submit", (event) => event.preventDefault());
  // `fixed` names the parameters the current view sets by itself (their control is off).
  return function update(values, href, fixed = new Set()) {
    for (const [name, { write, input }] of controls) {
      write(values[name]);
      input.disabled = fixed.has(name);
    }
    link.href = href;
  };
}

function control(param, lang, t) {
  const row = document.createElement("label");
  row.className = `param param-${param.type}`;
  const caption = document.createElement("span");
  caption.className = "param-label";
  caption.textContent = param.label[lang];
  row.append(caption);
  const input = param.type === "choice" ? document.createElement("select") : document.createElement("input");
  input.name = param.name;
  row.append(input);

  if (param.type === "choice") {
    for (const choice of param.choices) input.add(new Option(choice.label[lang], choice.value));
    return { row, read: () => input.value, write: (value) => (input.value = value) };
  }
  if (param.type === "bool") {
    input.type = "checkbox";
    return { row, read: () => (input.checked ? "1" : "0"), write: (value) => (input.checked = value) };
  }
  Object.assign(input, { min: param.range.min, max: param.range.max, step: param.range.step });
  if (param.nullable) {
    input.type = "number";
    input.placeholder = t("panel.auto");
    return { row, read: () => input.value, write: (value) => (input.value = value ?? "") };
  }
  input.type = "range";
  const output = document.createElement("output");
  row.append(output);
  return {
    row,
    read: () => input.value,
    write: (value) => {
      input.value = value;
      output.textContent = Number(value).toLocaleString(lang);
    },
  };
}
