// Messages come from the server's catalog (server/messages.toml), embedded in the page.
export function createTranslator(messages) {
  return function t(key, values = {}) {
    const text = messages[key];
    if (text === undefined) return key;
    return text.replace(/\{(\w+)\}/g, (whole, name) => (name in values ? String(values[name]) : whole));
  };
}
